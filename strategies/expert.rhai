// expert — the heuristic of docs/model.md §3:
//
// try untried joints in a random order until one moves; then the joints not yet moved, nearest
// to the last moved joint first, each once, until one moves; repeat. When every joint has moved,
// or every unmoved joint has failed since the last success, the least recently actuated joint.
//
// Everything the rule needs follows from two summaries of the history that the host reads at
// each decision: `ctx.last_actuated()` and `ctx.last_moved()`, the step at which each joint was
// last actuated and last moved (-1: never). A joint has been tried if it was ever actuated, and
// has failed since the last success if it was actuated after it. `ctx.nearest(from, among)` is
// the nearest of `among` to joint `from`, ties kept.

fn select(ctx) {
    let last = ctx.last_actuated();
    let moved = ctx.last_moved();
    let success = -1;   // the last step at which a joint moved
    let from = -1;      // the joint that moved then
    for j in 0..ctx.n { if moved[j] > success { success = moved[j]; from = j; } }

    let candidates = [];
    if success < 0 {
        for j in 0..ctx.n { if last[j] < 0 { candidates.push(j); } }   // untried
    } else {
        // Not moved yet, and not failed since the last success; the nearest of them.
        for j in 0..ctx.n { if moved[j] < 0 && last[j] <= success { candidates.push(j); } }
        candidates = ctx.nearest(from, candidates);
    }
    if candidates.is_empty() {
        // The joints actuated longest ago (never-actuated joints first).
        let oldest = last[0];
        for t in last { if t < oldest { oldest = t; } }
        for j in 0..ctx.n { if last[j] == oldest { candidates.push(j); } }
    }
    ctx.choose(candidates)
}
