// expert — the heuristic of docs/model.md §3, derived afresh from the history at every step:
//
// try untried joints in a random order until one moves; then the joints not yet moved, nearest
// to the last moved joint first, each once, until one moves; repeat. When every joint has moved,
// or every unmoved joint has failed since the last success, the least recently actuated joint.

fn select(ctx) {
    let n = ctx.n;
    let history = ctx.history;
    let moved = []; moved.pad(n, false);
    let tried = []; tried.pad(n, false);
    let last_success = -1;
    for (step, t) in history {
        tried[step.joint] = true;
        if step.moved { moved[step.joint] = true; last_success = t; }
    }

    let candidates = [];
    if last_success < 0 {
        for j in 0..n { if !tried[j] { candidates.push(j); } }
    } else {
        let failed_since = []; failed_since.pad(n, false);
        for t in (last_success + 1)..history.len() { failed_since[history[t].joint] = true; }
        let open = [];
        for j in 0..n { if !moved[j] && !failed_since[j] { open.push(j); } }
        candidates = nearest(ctx, history[last_success].joint, open);
    }
    if !candidates.is_empty() { return ctx.choose(candidates); }
    ctx.choose(least_recently_actuated(ctx, history))
}

// The joints of `among` nearest to joint `from` (all of them when distances tie).
fn nearest(ctx, from, among) {
    let d = [];
    for j in among { d.push(ctx.distance(from, j)); }
    let closest = d.min();
    let out = [];
    for i in 0..among.len() { if tied(d[i], closest) { out.push(among[i]); } }
    out
}

// The joints actuated longest ago (never-actuated joints first).
fn least_recently_actuated(ctx, history) {
    let last = []; last.pad(ctx.n, -1);
    for (step, t) in history { last[step.joint] = t; }
    let oldest = last[0];
    for t in last { oldest = min(oldest, t); }
    let out = [];
    for j in 0..ctx.n { if last[j] == oldest { out.push(j); } }
    out
}
