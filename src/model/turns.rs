//! Steady turns of a gait: every real root of the two balance equations,
//! interpreted for a fish (radius, period, direction, stability).
//!
//! # Stability class
//!
//! Averaged over a tail beat, the surge speed and the turn rate obey
//! `M dv/dt = (m/2) F(ω1, v)` and `I dω1/dt = (m/2) G(ω1, v)`, with `F`, `G` the
//! force and moment balances in the paper's normalisation and `M`, `I > 0` the
//! (unknown) mass and inertia. Linearised at a root, `d/dt (δv, δω1) = D J (δv, δω1)`
//! with `J = ∂(F, G)/∂(v, ω1)` and `D = diag(m/2M, m/2I)` positive. A 2×2
//! system is stable iff its determinant is positive and its trace negative;
//! `det(DJ) = det D · det J` has the sign of `det J`, and
//! `tr(DJ) = d₁ J₁₁ + d₂ J₂₂` with arbitrary `d₁, d₂ > 0`. Hence, for every
//! positive mass and inertia:
//!
//! * `det J < 0`: a saddle — never a stable turn;
//! * `det J > 0`, `J₁₁ < 0` and `J₂₂ < 0`: stable;
//! * `det J > 0`, `J₁₁ > 0` and `J₂₂ > 0`: unstable;
//! * `det J > 0` with mixed signs: stable or not depending on the ratio `M/I`;
//! * `det J = 0` (to rounding): marginal, a multiple root.

use fishturn_solver::{solve, Certificate, Quadratic, SolveError, Verdict};
use serde::Serialize;

use crate::coefficients::Coefficients;

/// Which way the fish turns.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Direction {
    /// Straight swimming (ω1 = 0).
    Straight,
    /// The circle's centre is on the side the tail is biased to.
    TowardBias,
    /// The circle's centre is on the side opposite the tail's bias.
    AwayFromBias,
    /// Counter-clockwise seen from above (ω1 > 0), no bias to refer to.
    Ccw,
    /// Clockwise (ω1 < 0), no bias to refer to.
    Cw,
}

impl Direction {
    /// The name used in the CSV and JSON output (as serialised).
    pub fn as_str(self) -> &'static str {
        match self {
            Direction::Straight => "straight",
            Direction::TowardBias => "toward_bias",
            Direction::AwayFromBias => "away_from_bias",
            Direction::Ccw => "ccw",
            Direction::Cw => "cw",
        }
    }
}

/// Stability class of a steady turn, valid for every positive mass and inertia.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Stability {
    /// Stable for every mass and inertia.
    Stable,
    /// Unstable for every mass and inertia.
    Unstable,
    /// A saddle: never stable.
    Saddle,
    /// Stable or not depending on the ratio of mass to inertia.
    DependsOnInertia,
    /// Degenerate Jacobian (multiple root).
    Marginal,
}

impl Stability {
    /// The name used in the CSV and JSON output (as serialised).
    pub fn as_str(self) -> &'static str {
        match self {
            Stability::Stable => "stable",
            Stability::Unstable => "unstable",
            Stability::Saddle => "saddle",
            Stability::DependsOnInertia => "depends_on_inertia",
            Stability::Marginal => "marginal",
        }
    }
}

/// One steady turn.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Turn {
    /// Turn rate ω1 (rad/s, signed; positive counter-clockwise).
    pub omega1: f64,
    /// Forward speed v = ω1·R (m/s); positive is forward swimming.
    pub v: f64,
    /// Signed turning radius R = v/ω1 (m); `None` for straight swimming.
    #[serde(rename = "R")]
    pub radius: Option<f64>,
    /// Turning period 2π/|ω1| (s); `None` for straight swimming.
    #[serde(rename = "T1")]
    pub period: Option<f64>,
    /// Whether the fish swims forward (v > 0).
    pub physical: bool,
    /// Turning direction.
    pub direction: Direction,
    /// Stability class.
    pub stability: Stability,
    /// Largest relative residual of the two balance equations.
    pub residual: f64,
    /// Sine of the crossing angle of the two balance curves (1 transversal, 0
    /// tangential), in the solver's balanced units (unchanged by rescaling ω1, v or
    /// either equation).
    pub crossing: f64,
    /// `|ω1|/ω0 = T0/T1`: turns per tail beat (`None` when the beat is unknown,
    /// as for bare coefficients).
    pub beat_ratio: Option<f64>,
    /// Whether the turn is slow against the beat, `|ω1|/ω0 ≤` [`MAX_BEAT_RATIO`],
    /// the averaged model's assumption (`None` when the beat is unknown).
    pub valid: Option<bool>,
    /// Where this point stands for a cluster, its count: the multiplicity with which
    /// the solver found it (2 or more) — a multiple root, or as many roots closer
    /// together than double precision separates (or, where the balances only nearly
    /// touch, none beside a proved one). `None` for a simple root. In a certified
    /// list a cluster is a proved multiple root; otherwise the list is not
    /// certified ([`Report::certified`]).
    pub cluster: Option<usize>,
    /// With the free planar body: its sway, drift angle, speed and eigenvalues
    /// ([`crate::planar`]); `None` for the paper's model (and then not serialised).
    #[serde(flatten)]
    pub planar: Option<crate::planar::PlanarTurn>,
}

/// The largest `|ω1|/ω0` of a `valid` turn: at most one turn per tail beat. Beyond
/// it, the simulator's periodic turn departs from the averaged root by an amount
/// that grows in proportion to `|ω1|/ω0` and exceeds the averaging's error on the
/// slow turns of the same body (`docs/simulation.md`, "Where the averages hold").
pub const MAX_BEAT_RATIO: f64 = 1.0;

impl Turn {
    /// Whether a fish can settle into this turn: forward, stable, and (when the
    /// beat is known) valid.
    pub fn settles(&self) -> bool {
        self.physical && self.stability == Stability::Stable && self.valid != Some(false)
    }
}

/// All steady turns at one gait point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Report {
    /// The isolated roots, by speed v from the fastest forward (then by ω1).
    pub roots: Vec<Turn>,
    /// Structure of the solution set: `isolated`, `curve`, `shared_line`, `inconsistent`.
    pub verdict: &'static str,
    /// Number of intersections at infinity (no finite steady state).
    pub at_infinity: usize,
    /// Whether the list is certified complete: every real root of the balance
    /// equations is in it (see [`fishturn_solver::Certificate`]). When `false`,
    /// every root listed is verified but one may be missing.
    pub certified: bool,
    /// How completeness was established: `direct`, `exhaustive`,
    /// `second_elimination`, `extended_precision`, `bezout` or `exact_count` (the
    /// planar body's three quadrics), or `uncertified`.
    pub certificate: &'static str,
}

/// The name of a certificate as reported (`Report::certificate`).
pub fn certificate_name(c: Certificate) -> &'static str {
    match c {
        Certificate::Direct => "direct",
        Certificate::Exhaustive => "exhaustive",
        Certificate::SecondElimination => "second_elimination",
        Certificate::ExtendedPrecision => "extended_precision",
        Certificate::Uncertified => "uncertified",
        Certificate::Bezout => "bezout",
        Certificate::ExactCount => "exact_count",
    }
}

/// Radius beyond which a turn counts as straight swimming (m).
pub const STRAIGHT_RADIUS: f64 = 1e12;

/// Every steady turn of gait `g` at `values`: [`steady_turns`] of its coefficients,
/// with the gait's bias side and beat frequency.
pub fn gait_turns(g: &crate::gait::GaitSpec, values: &[f64]) -> Result<Report, SolveError> {
    let c = crate::coefficients::coefficients(g, values);
    let omega0 = g.index("f").map(|i| std::f64::consts::TAU * values[i]);
    steady_turns(&c, g.bias_sign(values), omega0)
}

/// Enumerate every real steady turn. `bias` is the sign of the gait's bias
/// (+1: tail biased to +x'; -1: to -x'; 0: none), used for the direction;
/// `omega0` the tail's angular beat frequency 2πf, when known, for
/// [`Turn::beat_ratio`] and [`Turn::valid`].
///
/// Order: the turns a fish can settle into ([`Turn::settles`]) first, then the
/// others; within each, by speed from the fastest forward (then by ω1).
pub fn steady_turns(c: &Coefficients, bias: f64, omega0: Option<f64>) -> Result<Report, SolveError> {
    // unknowns (x, y) = (ω1, v): the coefficient order is already 1, x, x², y, xy, y²
    let p = Quadratic(c.a);
    let q = Quadratic(c.big_a);
    let sol = solve(&p, &q)?;
    let (verdict, at_infinity) = match sol.verdict {
        Verdict::Isolated { at_infinity } => ("isolated", at_infinity),
        Verdict::Curve => ("curve", 0),
        Verdict::SharedLine { .. } => ("shared_line", 0),
        Verdict::Inconsistent => ("inconsistent", 0),
    };
    let mut roots: Vec<Turn> = sol
        .roots
        .iter()
        .map(|r| Turn {
            cluster: r.multiple.then_some(2),
            ..turn(c, r.x, r.y, r.residual[0].max(r.residual[1]), r.crossing, bias, omega0)
        })
        .collect();
    // fastest forward first. Not by ω1: a mirror-symmetric gait's straight-swimming
    // roots have ω1 = 0 up to rounding noise, whose sign would decide the order (and a
    // sweep's branch numbers); the speeds of distinct roots are rarely both noise.
    roots.sort_by(|a, b| b.settles().cmp(&a.settles()).then(b.v.total_cmp(&a.v)).then(a.omega1.total_cmp(&b.omega1)));
    Ok(Report {
        roots,
        verdict,
        at_infinity,
        certified: sol.certified(),
        certificate: certificate_name(sol.certificate),
    })
}

fn turn(c: &Coefficients, w1: f64, v: f64, residual: f64, crossing: f64, bias: f64, omega0: Option<f64>) -> Turn {
    let beat_ratio = omega0.map(|w0| w1.abs() / w0);
    let straight = w1 == 0.0 || (v / w1).abs() > STRAIGHT_RADIUS;
    let (radius, period) = if straight { (None, None) } else { (Some(v / w1), Some(std::f64::consts::TAU / w1.abs())) };
    // centre of the circle is at -R x' from the fish: side sign = -sign(R)
    let direction = if straight {
        Direction::Straight
    } else if bias == 0.0 {
        if w1 > 0.0 {
            Direction::Ccw
        } else {
            Direction::Cw
        }
    } else {
        let centre_side = -(v / w1).signum();
        if centre_side == bias.signum() {
            Direction::TowardBias
        } else {
            Direction::AwayFromBias
        }
    };
    Turn {
        omega1: w1,
        v,
        radius,
        period,
        physical: v > 0.0,
        direction,
        stability: stability(c, w1, v),
        residual,
        crossing,
        beat_ratio,
        valid: beat_ratio.map(|r| r <= MAX_BEAT_RATIO),
        cluster: None,
        planar: None,
    }
}

/// Stability class at `(ω1, v)`; see the module documentation.
pub fn stability(c: &Coefficients, w1: f64, v: f64) -> Stability {
    let (a, g) = (&c.a, &c.big_a);
    // J = ∂(F, G)/∂(v, ω1)
    let j11 = a[3] + a[4] * w1 + 2.0 * a[5] * v;
    let j12 = a[1] + 2.0 * a[2] * w1 + a[4] * v;
    let j21 = g[3] + g[4] * w1 + 2.0 * g[5] * v;
    let j22 = g[1] + 2.0 * g[2] * w1 + g[4] * v;
    let det = j11 * j22 - j12 * j21;
    let scale = (j11 * j22).abs() + (j12 * j21).abs();
    if det.abs() <= 1e-10 * scale || scale == 0.0 {
        Stability::Marginal
    } else if det < 0.0 {
        Stability::Saddle
    } else if j11 < 0.0 && j22 < 0.0 {
        Stability::Stable
    } else if j11 > 0.0 && j22 > 0.0 {
        Stability::Unstable
    } else {
        Stability::DependsOnInertia
    }
}

impl Report {
    /// An aligned, human-readable table.
    pub fn table(&self) -> String {
        let planar = self.roots.iter().any(|t| t.planar.is_some());
        let mut s = format!(
            "{:>14} {:>14} {:>14} {:>12} {:>8} {:>15} {:>18} {:>9} {:>8} {:>5}{}\n",
            "omega1 [rad/s]",
            "v [m/s]",
            "R [m]",
            "T1 [s]",
            "physical",
            "direction",
            "stability",
            "residual",
            "|w1|/w0",
            "valid",
            if planar { format!(" {:>14} {:>10}", "u [m/s]", "beta [deg]") } else { String::new() }
        );
        for t in &self.roots {
            let r = t.radius.map_or("straight".to_string(), |r| format!("{r:.6e}"));
            let p = t.period.map_or("-".to_string(), |p| format!("{p:.5}"));
            let extra = t.planar.map_or(String::new(), |p| format!(" {:>14.6e} {:>10.3}", p.u, p.beta.to_degrees()));
            s.push_str(&format!(
                "{:>14.6e} {:>14.6e} {:>14} {:>12} {:>8} {:>15} {:>18} {:>9.1e} {:>8} {:>5}{extra}\n",
                t.omega1,
                t.v,
                r,
                p,
                if t.physical { "yes" } else { "no" },
                serde_json::to_value(t.direction).ok().and_then(|v| v.as_str().map(String::from)).unwrap_or_default(),
                serde_json::to_value(t.stability).ok().and_then(|v| v.as_str().map(String::from)).unwrap_or_default(),
                t.residual,
                t.beat_ratio.map_or("-".to_string(), |r| format!("{r:.4}")),
                t.valid.map_or("-", |v| if v { "yes" } else { "NO" }),
            ));
        }
        if self.roots.is_empty() {
            s.push_str("(no real steady state)\n");
        }
        if self.roots.iter().any(|t| t.valid == Some(false)) {
            s.push_str(&format!(
                "note: valid = NO: the turn is faster than the tail beat (|w1|/w0 > {MAX_BEAT_RATIO}), outside the \
                 averaged model's assumption (see docs/simulation.md)\n"
            ));
        }
        if self.verdict != "isolated" {
            s.push_str(&format!(
                "note: the balance equations are degenerate ({}); the roots above are the isolated ones\n",
                self.verdict
            ));
        }
        for t in self.roots.iter().filter(|t| t.cluster.is_some()) {
            let n = t.cluster.unwrap_or(2);
            s.push_str(&if self.certified {
                let what = if n == 2 { "a double root".to_string() } else { format!("a root of multiplicity {n}") };
                format!("note: the root at omega1 = {:.6e}, v = {:.6e} is {what}\n", t.omega1, t.v)
            } else {
                format!(
                    "warning: the root at omega1 = {:.6e}, v = {:.6e} stands for a cluster of {n} that double \
                     precision does not separate (a multiple root, or roots closer together than rounding)\n",
                    t.omega1, t.v
                )
            });
        }
        if !self.certified {
            s.push_str(
                "warning: completeness not certified: every root above is verified, but one may be missing \
                 (the balance curves nearly touch within rounding)\n",
            );
        }
        if self.at_infinity > 0 {
            s.push_str(&format!("note: {} intersection(s) of the balance conics lie at infinity\n", self.at_infinity));
        }
        s
    }
}

/// `x` to `digits` significant digits, positional where that stays short (the
/// tables' body constants).
pub fn significant(x: f64, digits: usize) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let exponent = x.abs().log10().floor() as i32;
    if (-3..5).contains(&exponent) {
        let decimals = (digits as i32 - 1 - exponent).max(0) as usize;
        format!("{x:.decimals$}")
    } else {
        format!("{x:.prec$e}", prec = digits - 1)
    }
}
