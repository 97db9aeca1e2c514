// expectimax — depth-d expectimax of the KL from the root belief b0 to the leaf (docs/model.md §3 extra):
//
//     V_1(b) = max_j E_ℓ KL(b0 ‖ b')
//     V_d(b) = max_j E_ℓ V_{d−1}(b')          (b' at the configuration the outcome leaves)
//
// A joint's score is its depth-d value at the root, E_ℓ V_{d−1}(b'), and the host acts on the
// best. d = 1 is maxce, d = 2 is maxce2_full (and chooses exactly like them). The work grows as
// (2N)^d: d = 3 at N = 6 visits 1728 leaves per decision. The depth is a parameter:
// `lockbox run --strategy strategies/expectimax.rhai --param depth=2`.

fn params() { #{ depth: 3 } }

fn score(ctx, j) {
    let b0 = ctx.belief;
    expected(b0, b0, j, ctx.params.depth)
}

// E_ℓ V_{d−1}(b') of acting on j from b, with E_ℓ KL(b0 ‖ b') at the last step.
fn expected(b0, b, j, d) {
    if d <= 1 { return b0.expected_kl(b, j); }
    let value = 0.0;
    for o in b.outcomes(j) { value += o.p * best(b0, o.belief, d - 1); }
    value
}

// V_d(b) = max_j E_ℓ V_{d−1}(b').
fn best(b0, b, d) {
    let values = [];
    for j in 0..b.n { values.push(expected(b0, b, j, d)); }
    values.max()
}
