//! Symbols and small helpers over symbolica atoms.
//!
//! Every symbol lives in the namespace `gait`, so names read back with
//! `get_stripped_name` are exactly the names written in gait files.

use std::collections::BTreeSet;

use symbolica::atom::{Atom, AtomCore, AtomView};
use symbolica::coefficient::CoefficientView;
use symbolica::parser::ParseSettings;

use crate::error::{CodegenError, Located};

/// Namespace of every symbol the generator creates.
pub const NAMESPACE: &str = "gait";

/// The phase variable `s = omega0*t` of time functions.
pub const PHASE: &str = "s";
/// Arc length along the tail from its base.
pub const ARC: &str = "a";
/// Turn rate unknown.
pub const TURN: &str = "w1";
/// Forward speed unknown `v = w1*R`.
pub const SPEED: &str = "v";
/// Angular frequency of the gait `2*pi*f`.
pub const OMEGA0: &str = "omega0";

/// Opaque, numerically stable functions of `x = phi_1*a` used by tangent-angle
/// centrelines (see `special.rs` of the runtime library). The generator never
/// differentiates them: the kinematics are built from their defining integrals.
pub const CHORD_FUNCTIONS: &[(&str, &str)] =
    &[("chsin", "sin"), ("chcos", "cos"), ("chc0", "c0"), ("chs0", "s0"), ("chc1", "c1"), ("chs1", "s1")];

/// The second moments `C2, S2` of the chord (`special::chord2`), needed only by the
/// accelerations of the instantaneous force. `(name, field of special::Chord2)`.
pub const CHORD2_FUNCTIONS: &[(&str, &str)] = &[("chc2", "c2"), ("chs2", "s2")];

/// `sinc x = sin x / x` and its derivatives (`special::sinc` of the runtime
/// library): gait expressions may call `sinc`; the others appear only from
/// [`derivative`]. `(name, field of special::Sinc)`.
pub const SINC_FUNCTIONS: &[(&str, &str)] = &[("sinc", "f"), ("sinc1", "d1"), ("sinc2", "d2"), ("sinc3", "d3")];

/// Name of the time-derivative symbol of time function `q`.
pub fn dot_name(q: &str) -> String {
    format!("{q}dot")
}

/// Name of the second-time-derivative symbol of time function `q`.
pub fn ddot_name(q: &str) -> String {
    format!("{q}ddot")
}

/// The symbol of `dv/dt` in the instantaneous force and moment.
pub const SPEED_RATE: &str = "vdot";
/// The symbol of `dw1/dt` in the instantaneous force and moment.
pub const TURN_RATE: &str = "w1dot";
/// The symbol of the body's lateral (sideslip) velocity `u` of O′ along x′ in the
/// instantaneous force and moment (reserved prefix: no gait can use the name).
pub const SLIP: &str = "tail_u";
/// The symbol of `du/dt`.
pub const SLIP_RATE: &str = "tail_udot";

/// The atom of a plain symbol in the `gait` namespace.
pub fn var(name: &str) -> Atom {
    Atom::parse(name, NAMESPACE, ParseSettings::default()).expect("internal symbol names parse")
}

/// The atom `name(arg)` for a function symbol in the `gait` namespace.
pub fn call(name: &str, arg: &Atom) -> Atom {
    let f = var(name);
    let sym = f.get_symbol().expect("a variable atom has a symbol");
    sym.call(arg.clone())
}

/// The name symbolica gives Euler's number: it parses `exp(x)` as `𝑒^x`.
pub const EULER: &str = "𝑒";

/// Whether `v` is Euler's number (the base of a parsed `exp`).
pub fn is_euler(v: AtomView<'_>) -> bool {
    matches!(v, AtomView::Var(x) if x.get_symbol().get_stripped_name() == EULER)
}

/// Functions a gait expression may call.
pub const ALLOWED_FUNCTIONS: &[&str] = &["sin", "cos", "exp", "log", "sqrt", "sinc"];

/// Parse an expression from a gait file, checking that it only uses `allowed`
/// symbols and the functions of [`ALLOWED_FUNCTIONS`], and no decimal literals.
pub fn parse_checked(loc: &Located<String>, what: &str, allowed: &BTreeSet<String>) -> Result<Atom, CodegenError> {
    let atom = Atom::parse(loc.value.as_str(), NAMESPACE, ParseSettings::default())
        .map_err(|e| CodegenError::at(loc, format!("{what}: cannot parse `{}`: {}", loc.value, e.trim())))?;
    let mut problem: Option<String> = None;
    check(atom.as_view(), allowed, &mut problem);
    if let Some(p) = problem {
        let mut names: Vec<&str> = allowed.iter().map(|s| s.as_str()).collect();
        names.sort();
        return Err(CodegenError::at(loc, format!("{what}: {p} (known symbols here: {})", names.join(", "))));
    }
    Ok(atom)
}

fn check(v: AtomView<'_>, allowed: &BTreeSet<String>, problem: &mut Option<String>) {
    if problem.is_some() {
        return;
    }
    match v {
        AtomView::Num(n) => {
            if !matches!(n.get_coeff_view(), CoefficientView::Natural(_, _, 0, _)) {
                *problem = Some(
                    "only integer and rational literals are allowed (write 1/2, or make the number a parameter)".into(),
                );
            }
        }
        AtomView::Var(x) => {
            let name = x.get_symbol().get_stripped_name().to_string();
            if !allowed.contains(&name) && name != EULER {
                *problem = Some(format!("unknown symbol `{name}`"));
            }
        }
        AtomView::Fun(f) => {
            let name = f.get_symbol().get_stripped_name().to_string();
            if !ALLOWED_FUNCTIONS.contains(&name.as_str()) {
                *problem = Some(format!("unknown function `{name}` (allowed: {})", ALLOWED_FUNCTIONS.join(", ")));
                return;
            }
            for a in f.iter() {
                check(a, allowed, problem);
            }
        }
        AtomView::Pow(p) => {
            let (b, e) = p.get_base_exp();
            check(b, allowed, problem);
            check(e, allowed, problem);
        }
        AtomView::Mul(m) => m.iter().for_each(|a| check(a, allowed, problem)),
        AtomView::Add(m) => m.iter().for_each(|a| check(a, allowed, problem)),
    }
}

/// Whether the atom depends on the symbol `s` only through `sin(s)`, so that it
/// is unchanged by `s → π − s` (trivially true if it does not mention `s`).
pub fn only_through_sin(v: AtomView<'_>, s: &str) -> bool {
    match v {
        AtomView::Num(_) => true,
        AtomView::Var(x) => x.get_symbol().get_stripped_name() != s,
        AtomView::Fun(f) => {
            let is_sin_of_s = f.get_symbol().get_stripped_name() == "sin"
                && f.get_nargs() == 1
                && f.iter().all(|a| matches!(a, AtomView::Var(x) if x.get_symbol().get_stripped_name() == s));
            is_sin_of_s || f.iter().all(|a| only_through_sin(a, s))
        }
        AtomView::Pow(p) => {
            let (b, e) = p.get_base_exp();
            only_through_sin(b, s) && only_through_sin(e, s)
        }
        AtomView::Mul(m) => m.iter().all(|a| only_through_sin(a, s)),
        AtomView::Add(m) => m.iter().all(|a| only_through_sin(a, s)),
    }
}

/// Whether the atom mentions the symbol `name` anywhere.
pub fn mentions(v: AtomView<'_>, name: &str) -> bool {
    match v {
        AtomView::Num(_) => false,
        AtomView::Var(x) => x.get_symbol().get_stripped_name() == name,
        AtomView::Fun(f) => f.iter().any(|a| mentions(a, name)),
        AtomView::Pow(p) => {
            let (b, e) = p.get_base_exp();
            mentions(b, name) || mentions(e, name)
        }
        AtomView::Mul(m) => m.iter().any(|a| mentions(a, name)),
        AtomView::Add(m) => m.iter().any(|a| mentions(a, name)),
    }
}

/// The terms of a sum (a non-sum is one term).
pub fn terms(v: AtomView<'_>) -> Vec<AtomView<'_>> {
    match v {
        AtomView::Add(a) => a.iter().collect(),
        _ if v.is_zero() => vec![],
        _ => vec![v],
    }
}

/// The factors of a product (a non-product is one factor).
pub fn factors(v: AtomView<'_>) -> Vec<AtomView<'_>> {
    match v {
        AtomView::Mul(m) => m.iter().collect(),
        _ => vec![v],
    }
}

/// If `v` is `x^n` (or `x`) for the variable `name` with a non-negative integer `n`, return `n`.
pub fn power_of(v: AtomView<'_>, name: &str) -> Option<u32> {
    match v {
        AtomView::Var(x) if x.get_symbol().get_stripped_name() == name => Some(1),
        AtomView::Pow(p) => {
            let (b, e) = p.get_base_exp();
            match (b, e) {
                (AtomView::Var(x), AtomView::Num(n)) if x.get_symbol().get_stripped_name() == name => {
                    match n.get_coeff_view() {
                        CoefficientView::Natural(k, 1, 0, _) if k >= 0 => Some(k as u32),
                        _ => None,
                    }
                }
                _ => None,
            }
        }
        _ => None,
    }
}

/// Split a monomial-like term into its degree in `name` and the rest, if the
/// term is polynomial in `name` (the symbol appears only as `name^k`).
pub fn split_power(term: AtomView<'_>, name: &str) -> Option<(u32, Atom)> {
    let mut degree = 0;
    let mut rest = Atom::num(1);
    for f in factors(term) {
        if let Some(k) = power_of(f, name) {
            degree += k;
        } else if mentions(f, name) {
            return None;
        } else {
            rest *= f.to_owned();
        }
    }
    Some((degree, rest))
}

/// Rebuild an atom bottom-up, giving `map` the chance to replace each rebuilt node.
pub fn map_bottom_up(v: AtomView<'_>, map: &dyn Fn(Atom) -> Atom) -> Atom {
    let rebuilt = match v {
        AtomView::Num(_) | AtomView::Var(_) => v.to_owned(),
        AtomView::Fun(f) => {
            let args: Vec<Atom> = f.iter().map(|a| map_bottom_up(a, map)).collect();
            f.get_symbol().call_args(args.iter().map(|a| a.as_view()))
        }
        AtomView::Pow(p) => {
            let (b, e) = p.get_base_exp();
            map_bottom_up(b, map).pow(map_bottom_up(e, map))
        }
        AtomView::Mul(m) => m.iter().fold(Atom::num(1), |acc, a| acc * map_bottom_up(a, map)),
        AtomView::Add(m) => m.iter().fold(Atom::num(0), |acc, a| acc + map_bottom_up(a, map)),
    };
    map(rebuilt)
}

/// Reduce even powers of cosines with `cos(x)^2 = 1 - sin(x)^2` (also for the
/// chord functions `chcos`/`chsin`), then expand: a canonical form in which
/// every cosine appears at most linearly.
pub fn reduce_trig(e: &Atom) -> Atom {
    let rule = |x: Atom| -> Atom {
        if let AtomView::Pow(p) = x.as_view() {
            let (b, ex) = p.get_base_exp();
            if let (AtomView::Fun(f), AtomView::Num(n)) = (b, ex) {
                let fname = f.get_symbol().get_stripped_name().to_string();
                let fname = fname.as_str();
                let partner = match fname {
                    "cos" => Some("sin"),
                    "chcos" => Some("chsin"),
                    _ => None,
                };
                if let (Some(partner), CoefficientView::Natural(k, 1, 0, _)) = (partner, n.get_coeff_view()) {
                    if k >= 2 && f.get_nargs() == 1 {
                        let arg = f.get(0).to_owned();
                        let s = if partner == "sin" { arg.sin() } else { call(partner, &arg) };
                        let one_minus = Atom::num(1) - s.pow(Atom::num(2));
                        let mut out = one_minus.pow(Atom::num(k / 2));
                        if k % 2 == 1 {
                            out *= b.to_owned();
                        }
                        return out;
                    }
                }
            }
        }
        x
    };
    let mut cur = e.expand();
    for _ in 0..8 {
        let next = map_bottom_up(cur.as_view(), &rule).expand();
        if next == cur {
            break;
        }
        cur = next;
    }
    cur
}

/// `d e / d name`, symbolically, for the expressions of gait files (sums,
/// products, powers with constant exponents, `sin cos exp log sqrt sinc`) and the
/// derivatives of `sinc` it produces (`sinc1`, `sinc2`, `sinc3`: a further one is
/// an error). Written here rather than taken from symbolica so that `sinc` is
/// differentiated into functions that are evaluated without cancellation.
pub fn derivative(e: AtomView<'_>, name: &str) -> Result<Atom, String> {
    let zero = Atom::num(0);
    Ok(match e {
        AtomView::Num(_) => zero,
        AtomView::Var(x) => Atom::num(i64::from(x.get_symbol().get_stripped_name() == name)),
        AtomView::Add(a) => {
            let mut out = zero;
            for t in a.iter() {
                out += derivative(t, name)?;
            }
            out
        }
        AtomView::Mul(m) => {
            let f: Vec<AtomView<'_>> = m.iter().collect();
            let mut out = zero;
            for i in 0..f.len() {
                let d = derivative(f[i], name)?;
                if d.is_zero() {
                    continue;
                }
                let mut term = d;
                for (j, g) in f.iter().enumerate() {
                    if j != i {
                        term *= g.to_owned();
                    }
                }
                out += term;
            }
            out
        }
        AtomView::Pow(p) => {
            let (b, ex) = p.get_base_exp();
            if is_euler(b) {
                // exp(u)' = exp(u) u'
                let du = derivative(ex, name)?;
                return Ok(if du.is_zero() { zero } else { e.to_owned() * du });
            }
            if mentions(ex, name) {
                return Err(format!("cannot differentiate `{e}`: the exponent depends on `{name}`"));
            }
            let db = derivative(b, name)?;
            if db.is_zero() {
                return Ok(zero);
            }
            ex.to_owned() * b.to_owned().pow(ex.to_owned() - Atom::num(1)) * db
        }
        AtomView::Fun(f) => {
            let fname = f.get_symbol().get_stripped_name().to_string();
            if f.get_nargs() != 1 {
                return Err(format!("cannot differentiate `{e}`"));
            }
            let u = f.get(0).to_owned();
            let du = derivative(f.get(0), name)?;
            if du.is_zero() {
                return Ok(zero);
            }
            let outer = match fname.as_str() {
                "sin" => u.cos(),
                "cos" => -u.sin(),
                "exp" => e.to_owned(),
                "log" => Atom::num(1) / u,
                "sqrt" => Atom::num(1) / (Atom::num(2) * e.to_owned()),
                "sinc" => call("sinc1", &u),
                "sinc1" => call("sinc2", &u),
                "sinc2" => call("sinc3", &u),
                other => return Err(format!("cannot differentiate `{other}` (here: `{e}`)")),
            };
            outer * du
        }
    })
}

/// Expand `sin(±s + r)` and `cos(±s + r)`, with `r` free of the phase `s`, into
/// `sin s`, `cos s` (tabulated at the time nodes) times functions of `r` alone
/// (computed once per tail node): how a travelling wave's phase is separated from
/// its arc length.
pub fn expand_phase_trig(e: &Atom) -> Atom {
    let rule = |x: Atom| -> Atom {
        let AtomView::Fun(f) = x.as_view() else {
            return x;
        };
        let name = f.get_symbol().get_stripped_name().to_string();
        if (name != "sin" && name != "cos") || f.get_nargs() != 1 {
            return x;
        }
        let AtomView::Add(sum) = f.get(0) else {
            return x;
        };
        // split the argument into c·s (c = ±1) and the rest
        let mut c = 0i64;
        let mut rest = Atom::num(0);
        for t in sum.iter() {
            match t {
                AtomView::Var(v) if v.get_symbol().get_stripped_name() == PHASE => c += 1,
                AtomView::Mul(m)
                    if m.get_nargs() == 2
                        && m.iter().any(|a| matches!(a, AtomView::Var(v) if v.get_symbol().get_stripped_name() == PHASE))
                        && m.iter().any(|a| matches!(a, AtomView::Num(n) if matches!(n.get_coeff_view(), CoefficientView::Natural(-1, 1, 0, _)))) =>
                {
                    c -= 1
                }
                other => {
                    if mentions(other, PHASE) {
                        return x;
                    }
                    rest += other.to_owned();
                }
            }
        }
        if c != 1 && c != -1 {
            return x;
        }
        let s = var(PHASE);
        let (ss, cs) = (s.sin() * Atom::num(c), s.cos());
        let (sr, cr) = (rest.sin(), rest.cos());
        if name == "sin" {
            ss * cr + cs * sr
        } else {
            cs * cr - ss * sr
        }
    };
    map_bottom_up(e.as_view(), &rule).expand()
}

/// Evaluate an atom numerically with the given symbol values (`None` if a symbol
/// is missing, a function is unknown, or a number is not a plain rational).
pub fn eval_f64(v: AtomView<'_>, env: &dyn Fn(&str) -> Option<f64>) -> Option<f64> {
    Some(match v {
        AtomView::Num(n) => match n.get_coeff_view() {
            CoefficientView::Natural(p, q, 0, _) => p as f64 / q as f64,
            _ => return None,
        },
        AtomView::Var(x) if x.get_symbol().get_stripped_name() == EULER => std::f64::consts::E,
        AtomView::Var(x) => env(x.get_symbol().get_stripped_name())?,
        AtomView::Fun(f) => {
            let arg = eval_f64(f.get(0), env)?;
            match f.get_symbol().get_stripped_name() {
                "sin" => arg.sin(),
                "cos" => arg.cos(),
                "exp" => arg.exp(),
                "log" => arg.ln(),
                "sqrt" => arg.sqrt(),
                "sinc" => {
                    if arg == 0.0 {
                        1.0
                    } else {
                        arg.sin() / arg
                    }
                }
                _ => return None,
            }
        }
        AtomView::Pow(p) => {
            let (b, e) = p.get_base_exp();
            if is_euler(b) {
                eval_f64(e, env)?.exp()
            } else {
                eval_f64(b, env)?.powf(eval_f64(e, env)?)
            }
        }
        AtomView::Mul(m) => {
            let mut x = 1.0;
            for a in m.iter() {
                x *= eval_f64(a, env)?;
            }
            x
        }
        AtomView::Add(m) => {
            let mut x = 0.0;
            for a in m.iter() {
                x += eval_f64(a, env)?;
            }
            x
        }
    })
}

/// LaTeX for a symbol name: Greek letters, subscripts after `_`, dots for rates,
/// and the tail-node quantities of a nested tail (`X(a) = ∫_0^a sin φ`, ...).
pub fn symbol_latex(name: &str, rates: &[String]) -> String {
    if let Some(q) = rates.iter().find(|r| dot_name(r) == name) {
        return format!("\\dot{{{}}}", symbol_latex(q, &[]));
    }
    if let Some(rest) = name.strip_prefix("tail_") {
        let (what, at) = match rest.strip_suffix("_tip") {
            Some(w) => (w, "(L)"),
            None => (rest, ""),
        };
        let body = match what {
            "ix" => "X".to_string(),
            "iz" => "Z".to_string(),
            "sin" => "\\sin\\varphi".to_string(),
            "cos" => "\\cos\\varphi".to_string(),
            w => match (w.strip_prefix("ux_"), w.strip_prefix("uz_")) {
                (Some(r), _) => format!("U^{{({})}}_x", symbol_latex(r, &[])),
                (_, Some(r)) => format!("U^{{({})}}_z", symbol_latex(r, &[])),
                _ => format!("\\mathrm{{{w}}}"),
            },
        };
        return format!("{{{body}{at}}}");
    }
    let greek = [
        "alpha", "beta", "gamma", "delta", "epsilon", "zeta", "eta", "theta", "iota", "kappa", "lambda", "mu", "nu",
        "xi", "pi", "rho", "sigma", "tau", "upsilon", "phi", "chi", "psi", "omega",
    ];
    match name {
        "w1" => return "\\omega_1".to_string(),
        "omega0" => return "\\omega_0".to_string(),
        _ => {}
    }
    let (head, sub) = match name.split_once('_') {
        Some((h, s)) => (h, Some(s)),
        None => (name, None),
    };
    // trailing digits of the head become a subscript too: theta1_b -> \theta_{1,b}
    let digits_at =
        head.find(|c: char| c.is_ascii_digit()).filter(|&i| i > 0 && head[i..].chars().all(|c| c.is_ascii_digit()));
    let (base, digits) = match digits_at {
        Some(i) => (&head[..i], Some(&head[i..])),
        None => (head, None),
    };
    let head_tex = match base {
        "Cd" => "C_d".to_string(),
        h if greek.contains(&h) => format!("\\{h}"),
        h if h.len() > 1 => format!("\\mathrm{{{h}}}"),
        h => h.to_string(),
    };
    let subscript: Vec<&str> = digits.into_iter().chain(sub).collect();
    if subscript.is_empty() {
        head_tex
    } else {
        format!("{head_tex}_{{{}}}", subscript.join(","))
    }
}
