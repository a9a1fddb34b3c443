//! The periodic turns as the outputs show them: beside each averaged root in
//! JSON, a table under the averaged one, and the one-line note a table of
//! averaged roots gets when the body is known and its turn differs.

use std::fmt::Write as _;

use super::{Failure, PeriodicTurn, Setup};
use crate::turns::Report;

/// One averaged root's periodic turn, or why it has none.
pub type Outcome = Result<PeriodicTurn, Failure>;

/// The body and accuracy of a setup as the outputs describe them (`body`: the
/// planar body's own mass and inertia when `setup` has none).
pub fn setup_json(setup: &Setup, body: Option<crate::simulate::Body>) -> serde_json::Value {
    let b = setup.body.or(body);
    serde_json::json!({
        "M": b.map(|b| b.mass),
        "J": b.map(|b| b.inertia),
        "drag": if setup.body.is_some() { setup.drag } else { crate::simulate::Drag::Abs },
        "accuracy": setup.options.accuracy,
    })
}

/// The report's JSON with each root's `periodic` turn (or `null` beside a
/// `periodic_reason` and the `periodic_lambda` its branch reached), and the
/// setup under `periodic_setup`.
pub fn annotate(report: &Report, outcomes: &[Outcome], setup: serde_json::Value) -> serde_json::Value {
    let mut v = serde_json::to_value(report).unwrap_or(serde_json::Value::Null);
    if let Some(roots) = v.get_mut("roots").and_then(|r| r.as_array_mut()) {
        for (r, o) in roots.iter_mut().zip(outcomes) {
            if let Some(obj) = r.as_object_mut() {
                insert(obj, o);
            }
        }
    }
    if let Some(obj) = v.as_object_mut() {
        obj.insert("periodic_setup".into(), setup);
    }
    v
}

/// `periodic`, `periodic_reason` and `periodic_lambda` of one outcome into `obj`.
pub fn insert(obj: &mut serde_json::Map<String, serde_json::Value>, o: &Outcome) {
    match o {
        Ok(p) => {
            obj.insert("periodic".into(), serde_json::to_value(p).unwrap_or(serde_json::Value::Null));
            obj.insert("periodic_reason".into(), serde_json::Value::Null);
            obj.insert("periodic_lambda".into(), serde_json::json!(p.lambda));
        }
        Err(f) => {
            obj.insert("periodic".into(), serde_json::Value::Null);
            obj.insert("periodic_reason".into(), serde_json::json!(f.to_string()));
            obj.insert("periodic_lambda".into(), serde_json::json!(f.lambda()));
        }
    }
}

fn pct(x: f64) -> String {
    format!("{:+.3} %", 100.0 * x)
}

/// The body line above the table of periodic turns.
pub fn body_line(setup: &Setup, body: Option<crate::simulate::Body>) -> String {
    let b = setup.body.or(body);
    let drag = match (setup.body.is_some(), setup.drag) {
        (false, _) | (true, crate::simulate::Drag::Abs) => "v|v|",
        (true, crate::simulate::Drag::Square) => "v² (as the averaged model)",
    };
    // the shortest form when it is short (0.3), else four significant digits
    let g = |x: f64| {
        let short = format!("{x}");
        if short.len() <= 7 {
            short
        } else {
            crate::turns::significant(x, 4)
        }
    };
    format!(
        "M = {} kg, J = {} kg·m², drag {drag}",
        b.map_or("?".into(), |b| g(b.mass)),
        b.map_or("?".into(), |b| g(b.inertia))
    )
}

/// The periodic turns as a table under the averaged one: each root's cycle means,
/// the differences from the averaged root in ω1 and T1, the within-beat swing of
/// ω1, the largest Floquet multiplier and the stability it gives, or why the root
/// has no periodic turn.
pub fn table(report: &Report, outcomes: &[Outcome], body_line: &str) -> String {
    let planar = report.roots.iter().any(|t| t.planar.is_some());
    let mut s = format!(
        "periodic turns of the time-domain model ({body_line}; each root continued in the body's inertia from the \
         heavy-body limit, docs/periodic.md):\n"
    );
    let _ = writeln!(
        s,
        "{:>4} {:>14} {:>14} {:>14} {:>12} {:>10} {:>10} {:>10} {:>9} {:>10}{}",
        "root",
        "omega1 [rad/s]",
        "v [m/s]",
        "R [m]",
        "T1 [s]",
        "d omega1",
        "d T1",
        "pp omega1",
        "|mu| max",
        "stability",
        if planar { format!(" {:>14} {:>10}", "u [m/s]", "beta [deg]") } else { String::new() }
    );
    for (i, (t, o)) in report.roots.iter().zip(outcomes).enumerate() {
        match o {
            Ok(p) => {
                let r = p.radius.map_or("straight".to_string(), |r| format!("{r:.6e}"));
                let per = p.period.map_or("-".to_string(), |x| format!("{x:.5}"));
                let d_t1 = t.period.zip(p.period).map_or("-".to_string(), |(a, b)| pct((b - a) / a));
                let d_w = if t.omega1 != 0.0 { pct((p.omega1 - t.omega1) / t.omega1) } else { "-".into() };
                let mu = p.multipliers.first().map_or(f64::NAN, |m| m[0].hypot(m[1]));
                let extra = match (p.u, p.beta) {
                    (Some(u), Some(b)) => format!(" {u:>14.6e} {:>10.3}", b.to_degrees()),
                    _ => String::new(),
                };
                let _ = writeln!(
                    s,
                    "{i:>4} {:>14.6e} {:>14.6e} {r:>14} {per:>12} {d_w:>10} {d_t1:>10} {:>10.3e} {mu:>9.4} {:>10}{extra}",
                    p.omega1,
                    p.v,
                    p.pp_omega1,
                    p.stability.as_str(),
                );
            }
            Err(f) => {
                let _ = writeln!(s, "{i:>4} {f}: {}", consequence(f));
            }
        }
    }
    s
}

/// What a failure means for the user.
fn consequence(f: &Failure) -> &'static str {
    match f {
        Failure::Fold { .. } => {
            "the branch turns back before the body's own inertia; no periodic turn continues this root"
        }
        Failure::Diverged { .. } => "the branch runs off to unbounded velocities before the body's own inertia",
        Failure::Stalled { .. } => "the continuation could not follow the branch further (no periodic turn reported)",
        Failure::Singular => "the continuation cannot start",
        Failure::NotALimit => "use the v² drag (--drag square) to continue it",
    }
}

/// The note under a table of averaged roots when the body is known: where a turn
/// the fish settles into (forward, stable, valid) has a periodic turn more than 1 %
/// away in ω1 or T1, or none.
pub fn settling_note(report: &Report, outcomes: &[(usize, Outcome)], body_line: &str) -> Option<String> {
    let mut parts = Vec::new();
    for (i, o) in outcomes {
        let t = &report.roots[*i];
        match o {
            Ok(p) => {
                let dw = (p.omega1 - t.omega1) / t.omega1;
                let dt = t.period.zip(p.period).map(|(a, b)| (b - a) / a);
                if dw.abs() > 0.01 || dt.is_some_and(|d| d.abs() > 0.01) {
                    parts.push(format!(
                        "root {i} at omega1 {:.6e} rad/s ({}), T1 {}",
                        p.omega1,
                        pct(dw),
                        dt.map_or("-".into(), pct)
                    ));
                }
            }
            Err(f) => parts.push(format!("root {i} has no periodic turn ({f})")),
        }
    }
    (!parts.is_empty()).then(|| {
        format!(
            "note: at this body's inertia ({body_line}) the turn it settles into differs: {} (roots --periodic; \
             docs/periodic.md)\n",
            parts.join("; ")
        )
    })
}
