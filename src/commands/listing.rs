//! `fishturn gaits` and `fishturn presets`: what is built in.

use std::io::Write;

use fishturn::gait;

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
    Ok(())
}
