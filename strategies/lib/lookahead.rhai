// lookahead — shared steps of the two-step look-ahead strategies (maxce2.rhai, maxce2_full.rhai).
// Import it with `import "lookahead" as look;` and call `look::second_scores(b0, b)`.

// maxce's score of every second action from belief `b` (the belief after a first hypothetical
// step), measured from the root belief `b0`: for each joint j', E_ℓ2 KL(b0 ‖ b'') over the two
// outcomes of acting on j' from b. maxce2 averages them, maxce2_full takes the best.
fn second_scores(b0, b) {
    let scores = [];
    for j2 in 0..b.n { scores.push(b0.expected_kl(b, j2)); }
    scores
}
