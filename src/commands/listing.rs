//! `fishturn gaits` and `fishturn presets`: what is built in.

use std::io::Write;

use fishturn::{body, gait};

use super::fmt_num;

/// Run `gaits`.
pub fn gaits() -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    for g in gait::gaits() {
        writeln!(out, "{} — {}", g.name, g.description)?;
        writeln!(out, "  {:<10} {:<8} {:>14} {:>30}  description", "parameter", "unit", "default", "range")?;
        for p in g.parameters {
            writeln!(
                out,
                "  {:<10} {:<8} {:>14} {:>30}  {}",
                p.name,
                p.unit,
                fmt_num(p.default),
                format!("[{}, {}]", fmt_num(p.min), fmt_num(p.max)),
                p.description
            )?;
        }
        if !g.outputs.is_empty() {
            writeln!(out, "  {:<18} {:<8} description (design --limit NAME=MAX)", "output", "unit")?;
            for o in g.outputs {
                writeln!(out, "  {:<18} {:<8} {}", o.name, o.unit, o.description)?;
            }
        }
        writeln!(out)?;
    }
    Ok(())
}

/// Run `presets`.
pub fn presets() -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    for g in gait::gaits() {
        for p in g.presets {
            let vals: Vec<String> =
                g.parameters.iter().zip(p.values).map(|(q, v)| format!("{}={}", q.name, fmt_num(*v))).collect();
            writeln!(out, "{:<10} {:<12} {}", g.name, p.name, p.description)?;
            writeln!(out, "{:<23} {}", "", vals.join(" "))?;
        }
    }
    writeln!(out)?;
    writeln!(out, "planar bodies (--body planar --body-preset NAME; the gait preset of the same name uses it):")?;
    for p in body::presets() {
        writeln!(out, "{:<10} {:<12} {}", "body", p.name, p.description)?;
        writeln!(out, "{:<23} {}", "", p.shape)?;
        for ((q, v), source) in body::PARAMETERS.iter().zip(p.body.values()).zip(&p.sources) {
            writeln!(
                out,
                "{:<23} {:<5} = {:<11} {:<7} {}",
                "",
                q.name,
                fishturn::turns::significant(v, 5),
                q.unit,
                source
            )?;
        }
    }
    writeln!(out)?;
    writeln!(out, "fins (fishturn fin --preset NAME; docs/fin.md):")?;
    super::fin::presets(&mut out)?;
    Ok(())
}
