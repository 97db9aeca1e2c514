// The cheapest score there is: the interpreter's own cost of scoring every joint (a call of
// `fn score` per joint, inside one engine call per decision), measured by the script bench.
fn score(ctx, j) {
    0.0
}
