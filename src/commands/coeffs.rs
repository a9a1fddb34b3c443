//! `fishturn coeffs`: the 12 balance coefficients of a gait point.

use std::io::Write;

use fishturn::coefficients::{coefficients, Coefficients};
use fishturn::gait::GaitSpec;

use super::{fmt_num, paper_point, GaitArgs};

/// Run `coeffs`.
pub fn run(args: &GaitArgs) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    let (g, values) = paper_point(&args.point, "coeffs")?;
    let c = coefficients(g, &values);
    if args.json {
        let v = serde_json::json!({ "gait": g.name, "a": c.a, "A": c.big_a });
        writeln!(out, "{v}")?;
    } else {
        write!(out, "{}", coefficient_table(g, &values, &c))?;
    }
    Ok(())
}

fn coefficient_table(g: &GaitSpec, values: &[f64], c: &Coefficients) -> String {
    let mut s = format!("gait {}:", g.name);
    for (p, v) in g.parameters.iter().zip(values) {
        s.push_str(&format!(" {}={}", p.name, fmt_num(*v)));
    }
    s.push_str("\n\n");
    let mono = ["1", "ω1", "ω1²", "v", "ω1·v", "v²"];
    s.push_str(&format!("{:<6} {:>24}   {:<3} {:>24}\n", "", "force (eq. 11)", "", "moment (eq. 14)"));
    for (k, m) in mono.iter().enumerate() {
        s.push_str(&format!("{m:<6} a{k} = {:>+22.15e}   A{k} = {:>+22.15e}\n", c.a[k], c.big_a[k]));
    }
    s
}
