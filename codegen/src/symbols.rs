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

/// Name of the time-derivative symbol of time function `q`.
pub fn dot_name(q: &str) -> String {
    format!("{q}dot")
}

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

/// Functions a gait expression may call.
pub const ALLOWED_FUNCTIONS: &[&str] = &["sin", "cos", "exp", "log", "sqrt"];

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
            if !allowed.contains(&name) {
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

/// Evaluate an atom numerically with the given symbol values (`None` if a symbol
/// is missing, a function is unknown, or a number is not a plain rational).
pub fn eval_f64(v: AtomView<'_>, env: &dyn Fn(&str) -> Option<f64>) -> Option<f64> {
    Some(match v {
        AtomView::Num(n) => match n.get_coeff_view() {
            CoefficientView::Natural(p, q, 0, _) => p as f64 / q as f64,
            _ => return None,
        },
        AtomView::Var(x) => env(x.get_symbol().get_stripped_name())?,
        AtomView::Fun(f) => {
            let arg = eval_f64(f.get(0), env)?;
            match f.get_symbol().get_stripped_name() {
                "sin" => arg.sin(),
                "cos" => arg.cos(),
                "exp" => arg.exp(),
                "log" => arg.ln(),
                "sqrt" => arg.sqrt(),
                _ => return None,
            }
        }
        AtomView::Pow(p) => {
            let (b, e) = p.get_base_exp();
            eval_f64(b, env)?.powf(eval_f64(e, env)?)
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
