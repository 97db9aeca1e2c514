// lookahead — the two-step look-ahead shared by maxce2.rhai and maxce2_full.rhai.
// Import it with `import "lookahead" as look;` and call `look::two_step(b, j, "mean")`.

// E_ℓ1 [second]_j' E_ℓ2 KL(b ‖ b''): act on j, then on a second joint j' (any joint, j included)
// at the configuration the first outcome left; b'' holds both hypothetical readings. The second
// action's scores — maxce's score from each first outcome, b.expected_kls(o1.belief) — are
// averaged (`second` = "mean": j' at random, maxce2) or maximised ("max": j' chosen after
// seeing the first outcome, maxce2_full).
fn two_step(b, j, second) {
    let score = 0.0;
    for o1 in b.outcomes(j) {
        let scores = b.expected_kls(o1.belief);   // E_ℓ2 KL(b ‖ b'') for each j'
        let value = if second == "max" { scores.max() } else { scores.sum() / b.n };
        score += o1.p * value;
    }
    score
}
