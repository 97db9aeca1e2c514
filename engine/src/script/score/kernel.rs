//! Score kernels: a `fn score(ctx, j)` that is one arithmetic expression over the belief's
//! one-call primitives, evaluated without the interpreter.
//!
//! An acquisition function is most often a single expression — `ctx.belief.expected_kl(j)`,
//! `ctx.belief.expected_entropy_reduction(j) + ctx.params.c * ctx.belief.entropy(j)`. Interpreted,
//! each joint's score costs a script call, a property read and a method call: about 2 µs a joint
//! even for a constant score (`floor/interpreted` in benches/benches/script.rs), ten times the
//! native primitive it calls, so the interpreter, not the arithmetic, is the price of a
//! decision. When the script is loaded its `score` body is read once; if it is exactly one
//! expression made of
//!
//! - number literals, the joint parameter `j`, and `ctx.params.NAME` (a number parameter, fixed
//!   for the strategy's lifetime, so read once);
//! - `ctx.belief.P(args)` for the pure primitives of [`Primitive`] (`expected_kl`,
//!   `expected_entropy_reduction`, `two_step_kl`, `entropy`, `predictive`, `observations`), each
//!   the registered script method's arithmetic (the one-step scores with the configuration's
//!   cells found once per decision, the two-step ones for every joint at once, as the native
//!   strategies find them);
//! - `+`, `-`, `*`, `/` and unary `-`, with Rhai's own rules (integers checked, an integer with
//!   a float promoted to a float, floats IEEE),
//!
//! the host evaluates that tree in Rust instead ([`Kernel::score_all`]), with the same
//! operations in the same order, so the scores are the interpreter's to the last bit
//! (`kernel_scores_equal_the_interpreted_ones`). Anything else — a `let`, a loop, a call to a
//! script function, an import, `print`, the generator — leaves the score to the interpreter.
//!
//! A kernel cannot loop, allocate script data or print, and does a bounded amount of native
//! work, so the sandbox's limits cannot stop it — but they must stop what they would have
//! stopped: a kernel runs only when the operations limit is far above what the interpreter
//! would count ([`Kernel::fits`]). A kernel raises no error of its own: on anything the
//! interpreter would refuse (a joint out of range, an integer overflow, a division by zero)
//! it gives way and the decision is interpreted, which raises the positioned error; a NaN or
//! infinite score is refused by the host with the same message as an interpreted one.

use rhai::{ASTFlags, ASTNode, Expr, ImmutableString, Map, Stmt, AST, INT};

use crate::belief::Belief;
use crate::config::Config;
use crate::script::api::belief::SecondStep;
use crate::script::limits::ScriptLimits;
use crate::strategy::{Lookahead, LookaheadRule};

/// The belief primitives a kernel may call: pure, one native call each, returning a number.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Primitive {
    /// `b.expected_kl(j)`: [`crate::script::api::belief::expected_kl`] from the belief itself.
    ExpectedKl,
    /// `b.expected_entropy_reduction(j)`: [`crate::script::api::belief::expected_entropy_reduction`].
    ExpectedEntropyReduction,
    /// `b.entropy()`: the whole belief's entropy.
    Entropy,
    /// `b.entropy(j)`: joint `j`'s entropy.
    JointEntropy,
    /// `b.predictive(j)`: the probability that `j` is found locked here.
    Predictive,
    /// `b.observations(j)`: how many observations of `j` there are (an integer).
    Observations,
    /// `b.two_step_kl(j, "mean")` or `(j, "max")`: [`crate::script::api::belief::two_step_kl`], every
    /// joint's at once.
    TwoStepKl(SecondStep),
}

impl Primitive {
    /// The primitive a method call `name(args)` (the receiver not counted) stands for, and its
    /// joint argument if it has one.
    fn of<'a>(name: &str, args: &'a [Expr]) -> Option<(Primitive, Option<&'a Expr>)> {
        if let ("two_step_kl", [j, Expr::StringConstant(second, _)]) = (name, args) {
            return Some((Primitive::TwoStepKl(SecondStep::named(second)?), Some(j)));
        }
        let primitive = match (name, args.len()) {
            ("expected_kl", 1) => Primitive::ExpectedKl,
            ("expected_entropy_reduction", 1) => Primitive::ExpectedEntropyReduction,
            ("entropy", 0) => Primitive::Entropy,
            ("entropy", 1) => Primitive::JointEntropy,
            ("predictive", 1) => Primitive::Predictive,
            ("observations", 1) => Primitive::Observations,
            _ => return None,
        };
        Some((primitive, args.first()))
    }

    /// Its value on `belief` at `config`, for joint argument `j` (`None` for `entropy()`);
    /// `None` when `j` is not a joint of the box (the interpreter then raises the error).
    fn eval(self, at: &mut At, j: Option<Value>) -> Option<Value> {
        let (belief, config) = (at.belief, at.config);
        let joint = match j {
            Some(Value::Int(j)) => {
                Some(usize::try_from(j).ok().filter(|&j| j < belief.n_joints())?)
            }
            Some(Value::Float(_)) => return None,
            None => None,
        };
        let float = Value::Float;
        Some(match (self, joint) {
            // `b.expected_kl(j)` is `Belief::expected_kl(b, b, j)`: a sum over the joints of
            // `KL(b ‖ b')`, all of them 0 but the stepped one's `0 + step`, and adding +0.0 to a
            // sum changes no bit (nor can `0 + step` be −0.0), so it is the native maxce's
            // `expected_kl(0.0)` of the step's sums, computed here from the cells of the
            // configuration found once per decision, as the native strategy does.
            (Primitive::ExpectedKl, Some(j)) => {
                let cells = at.cells();
                let now = belief.joint(j);
                float(now.step_sums(now, |h| cells[h]).score().expected_kl(0.0))
            }
            (Primitive::ExpectedEntropyReduction, Some(j)) => {
                let cells = at.cells();
                float(crate::strategy::information_gain(belief, j, |h| cells[h]))
            }
            (Primitive::Entropy, None) => float(belief.entropy()),
            (Primitive::JointEntropy, Some(j)) => float(belief.joint_entropy(j)),
            (Primitive::Predictive, Some(j)) => float(belief.predictive_locked(j, config)),
            (Primitive::Observations, Some(j)) => {
                Value::Int(belief.joint(j).n_observations() as INT)
            }
            (Primitive::TwoStepKl(second), Some(j)) => float(at.two_step(second)[j]),
            _ => return None,
        })
    }

    /// The script method's name (a script function of that name would shadow it).
    fn name(self) -> &'static str {
        match self {
            Primitive::ExpectedKl => "expected_kl",
            Primitive::ExpectedEntropyReduction => "expected_entropy_reduction",
            Primitive::Entropy | Primitive::JointEntropy => "entropy",
            Primitive::Predictive => "predictive",
            Primitive::Observations => "observations",
            Primitive::TwoStepKl(_) => "two_step_kl",
        }
    }
}

/// The belief and configuration of the decision being scored.
struct At<'a> {
    belief: &'a Belief,
    config: &'a Config,
    /// Every hypothesis's cell at the configuration, found on first use (the caller's buffer).
    cells: &'a mut Vec<usize>,
    /// Every joint's two-step score, by second step, found on first use.
    two_step: Vec<(SecondStep, Vec<f64>)>,
}

impl At<'_> {
    /// Every joint's `b.two_step_kl(j, second)`, all found at once by the native look-ahead
    /// (`maxce2`, `maxce2_full`), whose arithmetic is that function's term for term
    /// ([`crate::strategy::Lookahead`]; the script cross-check holds the two equal bit for bit).
    fn two_step(&mut self, second: SecondStep) -> &[f64] {
        let i = match self.two_step.iter().position(|(s, _)| *s == second) {
            Some(i) => i,
            None => {
                let rule = match second {
                    SecondStep::Mean => LookaheadRule::PseudoTwoStep,
                    SecondStep::Max => LookaheadRule::FullTwoStep,
                };
                let mut scores = Vec::new();
                Lookahead::new(rule).score_all(self.belief, self.config, &mut scores);
                self.two_step.push((second, scores));
                self.two_step.len() - 1
            }
        };
        &self.two_step[i].1
    }

    /// Every hypothesis's cell at the configuration.
    fn cells(&mut self) -> &[usize] {
        if self.cells.is_empty() {
            let space = self.belief.space();
            self.cells
                .extend((0..space.len()).map(|h| space.cell_index(h, self.config)));
        }
        self.cells.as_slice()
    }
}

/// A number as Rhai holds it.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Value {
    /// An `INT`.
    Int(INT),
    /// A `FLOAT`.
    Float(f64),
}

impl Value {
    /// As a score: an integer converted to a float, as the host converts a returned integer.
    fn as_f64(self) -> f64 {
        match self {
            Value::Int(i) => i as f64,
            Value::Float(x) => x,
        }
    }
}

/// An arithmetic operator.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Op {
    Add,
    Sub,
    Mul,
    Div,
}

impl Op {
    fn of(name: &str) -> Option<Op> {
        Some(match name {
            "+" => Op::Add,
            "-" => Op::Sub,
            "*" => Op::Mul,
            "/" => Op::Div,
            _ => return None,
        })
    }

    /// `a op b` as Rhai's built-in operators compute it: integers checked (`None` on an
    /// overflow or a division by zero, which Rhai reports as an error), an integer with a
    /// float converted to a float first.
    fn apply(self, a: Value, b: Value) -> Option<Value> {
        match (a, b) {
            (Value::Int(x), Value::Int(y)) => Some(Value::Int(match self {
                Op::Add => x.checked_add(y)?,
                Op::Sub => x.checked_sub(y)?,
                Op::Mul => x.checked_mul(y)?,
                Op::Div if y == 0 => return None,
                Op::Div => x.checked_div(y)?,
            })),
            _ => {
                let (x, y) = (a.as_f64(), b.as_f64());
                Some(Value::Float(match self {
                    Op::Add => x + y,
                    Op::Sub => x - y,
                    Op::Mul => x * y,
                    Op::Div => x / y,
                }))
            }
        }
    }
}

/// A node of a kernel's expression.
#[derive(Clone, Debug, PartialEq)]
enum Node {
    /// A number literal, or a parameter once bound.
    Const(Value),
    /// The joint being scored.
    Joint,
    /// `ctx.params.NAME`, until the strategy's parameters are bound.
    Param(ImmutableString),
    /// `ctx.belief.P(arg)`.
    Belief(Primitive, Option<Box<Node>>),
    /// `-x`.
    Neg(Box<Node>),
    /// `a op b`.
    Arith(Op, Box<Node>, Box<Node>),
}

/// A score function read as an expression the host evaluates itself.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Kernel {
    root: Node,
    /// Number of nodes: the interpreter's work per joint grows with it.
    nodes: u64,
}

/// Operations the interpreter is taken to count per node of the expression and per joint,
/// above what it really counts (a few per node, and a call's own few): a kernel runs only
/// when the operations limit would allow this many ([`Kernel::fits`]).
const OPERATIONS_PER_NODE: u64 = 100;

impl Kernel {
    /// The kernel of `fn score(ctx, j)` in `ast`, if its body is one expression a kernel can
    /// evaluate and the script defines no function that would shadow a method or operator it
    /// uses.
    pub(crate) fn of_score(ast: &AST) -> Option<Kernel> {
        let def = ast
            .iter_functions()
            .find(|f| f.name == "score" && f.params.len() == 2)?;
        let (ctx, j) = (def.params[0].to_string(), def.params[1].to_string());
        // (`retain_functions`: `clone_functions_only_filtered` keeps every function of an AST
        // it copies into an empty one, in Rhai 1.27.)
        let mut only_score = ast.clone_functions_only();
        only_score.retain_functions(|_, _, name, params| name == "score" && params == 2);
        // The body's statements are the walk's top-level nodes.
        let mut top = Vec::new();
        only_score.walk(&mut |path: &[ASTNode]| {
            if let [ASTNode::Stmt(stmt)] = path {
                top.push(statement(stmt, &ctx, &j));
            }
            true
        });
        let root = match top.as_slice() {
            [Some(root)] => root.clone(),
            _ => return None,
        };
        let kernel = Kernel {
            nodes: root.count(),
            root,
        };
        let names = kernel.root.names();
        let shadowed = ast.iter_functions().any(|f| names.contains(&f.name));
        (!shadowed).then_some(kernel)
    }

    /// This kernel with `ctx.params.NAME` read from `params`; `None` if one of them is missing
    /// or not a number (the interpreter then says what it makes of that).
    pub(crate) fn bind(&self, params: &Map) -> Option<Kernel> {
        Some(Kernel {
            root: self.root.bind(params)?,
            nodes: self.nodes,
        })
    }

    /// Whether the limits could never stop the interpreted scores of `n` joints, so that the
    /// kernel may stand in for them: the operations limit is far above their count.
    pub(crate) fn fits(&self, limits: &ScriptLimits, n: usize) -> bool {
        let needed = (n as u64 + 1)
            .saturating_mul(self.nodes + 1)
            .saturating_mul(OPERATIONS_PER_NODE);
        limits.max_operations >= needed
    }

    /// Every joint's score on `belief` at `config`, joint 0 first, appended to `out` (integers
    /// converted to floats, as the host converts them); `false`, and `out` as it was, if one of
    /// them is something the interpreter would refuse, or if the belief model changes the
    /// hypothetical step: the primitives here are docs/model.md's closed forms, while the
    /// script's `expected_kl` and `two_step_kl` follow such a model by the definitions, so the
    /// interpreter decides then. `cells` is a buffer of the caller's.
    pub(crate) fn score_all(
        &self,
        belief: &Belief,
        config: &Config,
        cells: &mut Vec<usize>,
        out: &mut Vec<f64>,
    ) -> bool {
        if !belief.model().exact_steps() {
            return false;
        }
        cells.clear();
        let mut at = At {
            belief,
            config,
            cells,
            two_step: Vec::new(),
        };
        let start = out.len();
        for j in 0..belief.n_joints() {
            match self.root.eval(&mut at, j as INT) {
                Some(value) => out.push(value.as_f64()),
                None => {
                    out.truncate(start);
                    return false;
                }
            }
        }
        true
    }
}

impl Node {
    fn count(&self) -> u64 {
        1 + match self {
            Node::Const(_) | Node::Joint | Node::Param(_) => 0,
            Node::Belief(_, arg) => arg.as_ref().map_or(0, |a| a.count()),
            Node::Neg(x) => x.count(),
            Node::Arith(_, a, b) => a.count() + b.count(),
        }
    }

    /// The function names it calls (methods and operators).
    fn names(&self) -> Vec<&'static str> {
        match self {
            Node::Const(_) | Node::Joint | Node::Param(_) => Vec::new(),
            Node::Belief(p, arg) => {
                let mut names = vec![p.name(), "belief"];
                names.extend(arg.iter().flat_map(|a| a.names()));
                names
            }
            Node::Neg(x) => {
                let mut names = x.names();
                names.push("-");
                names
            }
            Node::Arith(op, a, b) => {
                let mut names = a.names();
                names.extend(b.names());
                names.push(match op {
                    Op::Add => "+",
                    Op::Sub => "-",
                    Op::Mul => "*",
                    Op::Div => "/",
                });
                names
            }
        }
    }

    fn bind(&self, params: &Map) -> Option<Node> {
        Some(match self {
            Node::Param(name) => {
                let value = params.get(name.as_str())?;
                if let Ok(x) = value.as_float() {
                    Node::Const(Value::Float(x))
                } else {
                    Node::Const(Value::Int(value.as_int().ok()?))
                }
            }
            Node::Const(_) | Node::Joint => self.clone(),
            Node::Belief(p, arg) => Node::Belief(
                *p,
                match arg {
                    Some(a) => Some(Box::new(a.bind(params)?)),
                    None => None,
                },
            ),
            Node::Neg(x) => Node::Neg(Box::new(x.bind(params)?)),
            Node::Arith(op, a, b) => {
                Node::Arith(*op, Box::new(a.bind(params)?), Box::new(b.bind(params)?))
            }
        })
    }

    fn eval(&self, at: &mut At, j: INT) -> Option<Value> {
        match self {
            Node::Const(v) => Some(*v),
            Node::Joint => Some(Value::Int(j)),
            // Unbound: the interpreter reads the parameter.
            Node::Param(_) => None,
            Node::Belief(p, arg) => {
                let arg = match arg {
                    Some(a) => Some(a.eval(at, j)?),
                    None => None,
                };
                p.eval(at, arg)
            }
            Node::Neg(x) => match x.eval(at, j)? {
                Value::Int(i) => Some(Value::Int(i.checked_neg()?)),
                Value::Float(f) => Some(Value::Float(-f)),
            },
            Node::Arith(op, a, b) => {
                let a = a.eval(at, j)?;
                let b = b.eval(at, j)?;
                op.apply(a, b)
            }
        }
    }
}

/// The statement `stmt` of a body as a node: an expression, or `return` of one.
fn statement(stmt: &Stmt, ctx: &str, j: &str) -> Option<Node> {
    match stmt {
        Stmt::Expr(e) => expression(e, ctx, j),
        Stmt::FnCall(call, _) => operator(&call.name, &call.args, call.is_operator_call(), ctx, j),
        Stmt::Return(Some(e), flags, _) if flags.is_empty() => expression(e, ctx, j),
        _ => None,
    }
}

/// The expression `e` as a node, if a kernel can evaluate it.
fn expression(e: &Expr, ctx: &str, j: &str) -> Option<Node> {
    match e {
        Expr::IntegerConstant(i, _) => Some(Node::Const(Value::Int(*i))),
        Expr::FloatConstant(x, _) => Some(Node::Const(Value::Float(**x))),
        Expr::Variable(v, _, _) if v.2.is_empty() && v.1.as_str() == j => Some(Node::Joint),
        Expr::FnCall(call, _) if call.namespace.is_empty() => {
            operator(&call.name, &call.args, call.is_operator_call(), ctx, j)
        }
        Expr::Dot(chain, flags, _) if !flags.contains(ASTFlags::NEGATED) => {
            // `ctx.belief.P(args)` or `ctx.params.NAME`: `ctx . (property . rest)` (`?.` is not).
            let Expr::Variable(v, _, _) = &chain.lhs else {
                return None;
            };
            if !v.2.is_empty() || v.1.as_str() != ctx {
                return None;
            }
            let Expr::Dot(rest, flags, _) = &chain.rhs else {
                return None;
            };
            if flags.contains(ASTFlags::NEGATED) {
                return None;
            }
            let Expr::Property(property, _) = &rest.lhs else {
                return None;
            };
            match (property.2.as_str(), &rest.rhs) {
                ("belief", Expr::MethodCall(call, _)) if call.namespace.is_empty() => {
                    let (primitive, arg) = Primitive::of(&call.name, &call.args)?;
                    let arg = match arg {
                        Some(a) => Some(Box::new(expression(a, ctx, j)?)),
                        None => None,
                    };
                    Some(Node::Belief(primitive, arg))
                }
                ("params", Expr::Property(name, _)) => Some(Node::Param(name.2.clone())),
                _ => None,
            }
        }
        _ => None,
    }
}

/// An operator call `name(args)` as a node.
fn operator(name: &str, args: &[Expr], is_operator: bool, ctx: &str, j: &str) -> Option<Node> {
    if !is_operator {
        return None;
    }
    match args {
        [x] if name == "-" => Some(Node::Neg(Box::new(expression(x, ctx, j)?))),
        [a, b] => Some(Node::Arith(
            Op::of(name)?,
            Box::new(expression(a, ctx, j)?),
            Box::new(expression(b, ctx, j)?),
        )),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use std::path::{Path, PathBuf};
    use std::sync::Arc;

    use rand::Rng;

    use super::super::strategy::ScriptStrategy;
    use super::*;
    use crate::belief::prior::Uniform;
    use crate::belief::{BetaPrior, HypothesisSpace, PriorContext};
    use crate::rng::rng_from_seed;
    use crate::robot::BoxDescription;
    use crate::script::ScriptHost;
    use crate::strategy::{DecisionContext, Strategy};

    /// Score scripts a kernel evaluates, with a parameter `w` (default 0.5) for some.
    const KERNELS: &[&str] = &[
        "fn score(ctx, j) { ctx.belief.expected_kl(j) }",
        "fn score(ctx, j) { ctx.belief.expected_entropy_reduction(j) }",
        "fn score(ctx, j) { (1.0 - ctx.belief.predictive(j)) * ctx.belief.expected_kl(j) }",
        "fn score(c, k) { return -c.belief.entropy(k) * 2 + c.belief.predictive(k) / 3.0; }",
        "fn params() { #{ w: 0.5 } }\nfn score(ctx, j) { ctx.belief.expected_kl(j) + ctx.params.w * ctx.belief.entropy() }",
        "fn params() { #{ w: 3 } }\nfn score(ctx, j) { ctx.belief.observations(j) * ctx.params.w - j / 2 + 1 }",
        "fn score(ctx, j) { ctx.belief.expected_kl(j); }",
        "fn score(ctx, j) { ctx.belief.two_step_kl(j, \"mean\") }",
        "fn score(ctx, j) { ctx.belief.two_step_kl(j, \"max\") - ctx.belief.expected_kl(j) }",
    ];

    /// Score scripts left to the interpreter.
    const INTERPRETED: &[&str] = &[
        "fn score(ctx, j) { let b = ctx.belief; b.expected_kl(j) }",
        "fn score(ctx, j) { ctx.belief.expected_kl(j) + ctx.random() }",
        "fn score(ctx, j) { if j == 0 { 1.0 } else { ctx.belief.entropy(j) } }",
        "fn score(ctx, j) { ctx.belief.outcomes(j)[0].p }",
        "fn score(ctx, j) { helper(ctx, j) }\nfn helper(ctx, j) { ctx.belief.expected_kl(j) }",
        // A script function of a primitive's name shadows the registered method.
        "fn expected_kl(b, j) { 1.0 }\nfn score(ctx, j) { ctx.belief.expected_kl(j) }",
        "const W = 2.0;\nfn score(ctx, j) { global::W * ctx.belief.entropy(j) }",
        "fn score(ctx, j) { print(j); ctx.belief.entropy(j) }",
        "fn score(ctx, j) { ctx.belief.two_step_kl(j, ctx.params.how) }",
    ];

    fn write(dir: &Path, i: usize, text: &str) -> PathBuf {
        let path = dir.join(format!("s{i}.rhai"));
        std::fs::write(&path, text).unwrap();
        path
    }

    fn line(n: usize) -> BoxDescription {
        use crate::layout::{JointKind, Limit};
        use crate::location::Location;
        use crate::robot::JointInfo;
        BoxDescription {
            joints: (0..n)
                .map(|j| JointInfo {
                    name: format!("j{j}"),
                    kind: JointKind::Revolute,
                    location: Location::planar(j as f64, 0.0),
                    limits: (0.0, 90.0),
                    open: Limit::Hi,
                })
                .collect(),
            goals: vec![n - 1],
        }
    }

    /// A random belief over `n` joints in which every joint has been tried.
    fn belief(n: usize, rng: &mut impl Rng) -> Belief {
        let ctx = PriorContext::new(line(n));
        let space = Arc::new(HypothesisSpace::one_to_one(n));
        let mut b = Belief::new(space, BetaPrior::default(), &mut Uniform, &ctx).unwrap();
        for k in 0..n + rng.gen_range(0..10) {
            let j = if k < n { k } else { rng.gen_range(0..n) };
            b.observe(
                j,
                &Config::from_word(rng.gen_range(0..1 << n)),
                rng.gen_bool(0.5),
            );
        }
        b
    }

    #[test]
    fn kernels_are_read_from_one_expression_over_pure_primitives() {
        let dir = tempfile::tempdir().unwrap();
        let limits = ScriptLimits::default();
        for (i, text) in KERNELS.iter().chain(INTERPRETED).enumerate() {
            let s = ScriptStrategy::load(&write(dir.path(), i, text), &ScriptHost::new(limits))
                .unwrap();
            assert_eq!(s.has_kernel(), i < KERNELS.len(), "{text}");
        }
        // A parameter that is not a number leaves the score to the interpreter.
        let text = "fn params() { #{ w: \"x\" } }\nfn score(ctx, j) { ctx.params.w * ctx.belief.entropy(j) }";
        let s =
            ScriptStrategy::load(&write(dir.path(), 99, text), &ScriptHost::new(limits)).unwrap();
        assert!(!s.has_kernel());
    }

    #[test]
    fn kernel_scores_equal_the_interpreted_ones() {
        let dir = tempfile::tempdir().unwrap();
        let limits = ScriptLimits::default();
        let mut rng = rng_from_seed(11);
        for case in 0..10 {
            let n = rng.gen_range(2..=6);
            let b = belief(n, &mut rng);
            let description = line(n);
            let ctx = DecisionContext {
                belief: &b,
                config: Config::from_word(rng.gen_range(0..1 << n)),
                step: n,
                history: &[],
                description: &description,
            };
            for (i, text) in KERNELS.iter().enumerate() {
                let path = write(dir.path(), i, text);
                let mut kernel = ScriptStrategy::load(&path, &ScriptHost::new(limits)).unwrap();
                assert!(kernel.has_kernel());
                let mut interpreted = ScriptStrategy::load(&path, &ScriptHost::new(limits))
                    .unwrap()
                    .interpreted();
                let (mut a, mut b) = (Vec::new(), Vec::new());
                let ja = kernel.select(&ctx, &mut rng_from_seed(case), &mut a);
                let jb = interpreted.select(&ctx, &mut rng_from_seed(case), &mut b);
                match (ja, jb) {
                    (Ok(ja), Ok(jb)) => {
                        assert_eq!(ja, jb, "{text}");
                        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                        assert_eq!(bits(&a), bits(&b), "{text}");
                    }
                    (Err(ea), Err(eb)) => assert_eq!(ea.to_string(), eb.to_string(), "{text}"),
                    (ja, jb) => panic!("{text}: kernel {ja:?}, interpreted {jb:?}"),
                }
            }
        }
    }

    #[test]
    fn a_kernel_gives_way_to_the_interpreter_for_its_errors() {
        let dir = tempfile::tempdir().unwrap();
        let limits = ScriptLimits::default();
        let n = 4;
        let b = belief(n, &mut rng_from_seed(3));
        let description = line(n);
        let ctx = DecisionContext {
            belief: &b,
            config: Config::from_word(0),
            step: n,
            history: &[],
            description: &description,
        };
        let cases = [
            // The last joint asks for joint 4, which the box does not have.
            (
                "fn score(ctx, j) { ctx.belief.expected_kl(j + 1) }",
                "joint 4 does not exist",
            ),
            (
                "fn score(ctx, j) { ctx.belief.observations(j) / 0 }",
                "Division by zero",
            ),
            (
                "fn score(ctx, j) { ctx.belief.entropy(j) / 0.0 }",
                "for joint 0",
            ),
        ];
        for (i, (text, says)) in cases.iter().enumerate() {
            let path = write(dir.path(), i, text);
            let mut s = ScriptStrategy::load(&path, &ScriptHost::new(limits)).unwrap();
            assert!(s.has_kernel(), "{text}");
            let err = s
                .select(&ctx, &mut rng_from_seed(1), &mut Vec::new())
                .unwrap_err()
                .to_string();
            let shown = path.display().to_string();
            assert!(err.contains(says) && err.contains(&shown), "{text}: {err}");
        }
    }

    #[test]
    fn a_low_operations_limit_stops_a_kernel_score_as_it_stops_the_interpreter() {
        let dir = tempfile::tempdir().unwrap();
        let path = write(dir.path(), 0, KERNELS[0]);
        let n = 5;
        let b = belief(n, &mut rng_from_seed(5));
        let description = line(n);
        let ctx = DecisionContext {
            belief: &b,
            config: Config::from_word(0),
            step: n,
            history: &[],
            description: &description,
        };
        let limits = ScriptLimits {
            max_operations: 10,
            ..ScriptLimits::default()
        };
        let mut s = ScriptStrategy::load(&path, &ScriptHost::new(limits)).unwrap();
        assert!(s.has_kernel());
        let err = s
            .select(&ctx, &mut rng_from_seed(1), &mut Vec::new())
            .unwrap_err()
            .to_string();
        assert!(err.contains("stopped after 10 operations"), "{err}");
    }
}
