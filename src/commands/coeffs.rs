//! `fishturn coeffs`: the 12 balance coefficients of a gait point, or with
//! `--body planar` the tail's 30 planar averages and its mean added mass.

use std::io::Write;

use fishturn::coefficients::{coefficients, Coefficients};
use fishturn::gait::{GaitSpec, PLANAR_MONOMIALS};
use fishturn::planar::TailAverages;
use fishturn::Model;

use super::{fmt_num, gait_point, GaitArgs};

/// Run `coeffs`.
pub fn run(args: &GaitArgs) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    let (model, values) = gait_point(&args.point)?;
    if model.is_planar() {
        return planar(&mut out, &model, &values, args.json);
    }
    let g = model.gait;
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

/// The planar averages: `F`, `G`, `L` (surge, yaw, sway) and the added mass, as
/// `solve --body planar` takes them.
fn planar(out: &mut impl Write, model: &Model, values: &[f64], json: bool) -> anyhow::Result<()> {
    let g = model.gait;
    let t = TailAverages::from_array(&(g.planar)(model.gait_values(values)));
    let added: Vec<f64> = t.added_mass.iter().flatten().copied().collect();
    if json {
        let v = serde_json::json!({ "gait": g.name, "body": "planar", "F": t.surge, "G": t.yaw, "L": t.sway, "added": added });
        writeln!(out, "{v}")?;
        return Ok(());
    }
    let mut s = format!("gait {}:", g.name);
    for (p, v) in g.parameters.iter().zip(values) {
        s.push_str(&format!(" {}={}", p.name, fmt_num(*v)));
    }
    s.push_str("\n\nthe tail's period averages x 2/m at constant (w1, v, u); the body's terms are not in them\n");
    s.push_str(&format!(
        "{:<6} {:>24}   {:<3} {:>24}   {:<3} {:>24}\n",
        "", "surge force", "", "moment", "", "lateral force"
    ));
    for (k, m) in PLANAR_MONOMIALS.iter().enumerate() {
        s.push_str(&format!(
            "{m:<6} F{k} = {:>+22.15e}   G{k} = {:>+22.15e}   L{k} = {:>+22.15e}\n",
            t.surge[k], t.yaw[k], t.sway[k]
        ));
    }
    s.push_str("\nmean added mass x 2/m (force per unit acceleration):\n");
    for (name, row) in ["surge", "moment", "lateral"].iter().zip(t.added_mass) {
        s.push_str(&format!("{name:<8} u' {:>+22.15e}   v' {:>+22.15e}   w1' {:>+22.15e}\n", row[0], row[1], row[2]));
    }
    write!(out, "{s}")?;
    Ok(())
}
