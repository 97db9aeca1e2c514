// expert — the heuristic of docs/model.md §3:
//
// try untried joints in a random order until one moves; then the joints not yet moved, nearest
// to the last moved joint first, each once, until one moves; repeat. When every joint has moved,
// or every unmoved joint has failed since the last success, the least recently actuated joint.
//
// What the rule needs is kept in `ctx.state` and updated with the new steps only
// (`ctx.history_from`), so a decision costs the same at step 30 as at step 1.

fn select(ctx) {
    let s = ctx.state;
    if s.seen == () || s.seen > ctx.step { s = fresh(ctx.n); }   // a new trial (or history)
    for step in ctx.history_from(s.seen) {
        let j = step.joint;
        s.tried[j] = true;
        s.last[j] = s.seen;
        if step.moved {
            s.moved[j] = true;
            s.last_success = s.seen;
            s.from = j;
            s.failed_since = all(ctx.n, false);
        } else if s.last_success >= 0 {
            s.failed_since[j] = true;
        }
        s.seen += 1;
    }
    ctx.state = s;

    let candidates = [];
    if s.last_success < 0 {
        for j in 0..ctx.n { if !s.tried[j] { candidates.push(j); } }
    } else {
        let open = [];
        for j in 0..ctx.n { if !s.moved[j] && !s.failed_since[j] { open.push(j); } }
        candidates = nearest(ctx, s.from, open);
    }
    if !candidates.is_empty() { return ctx.choose(candidates); }
    ctx.choose(least_recently_actuated(s.last))
}

// What the rule knows before the first step: nothing tried, moved or failed.
fn fresh(n) {
    #{ seen: 0, tried: all(n, false), moved: all(n, false), failed_since: all(n, false),
       last: all(n, -1), last_success: -1, from: -1 }
}

// `[value, value, …]`, n of them.
fn all(n, value) {
    let a = [];
    a.pad(n, value);
    a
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

// The joints actuated longest ago (never-actuated joints first), from each joint's last step.
fn least_recently_actuated(last) {
    let oldest = last[0];
    for t in last { oldest = min(oldest, t); }
    let out = [];
    for j in 0..last.len() { if last[j] == oldest { out.push(j); } }
    out
}
