//! The body of the free planar model: mass, inertia, the body's added masses, and
//! the quasi-steady forces of a body that may slip sideways (cross-flow drag, the
//! lift of a small drift angle, quadratic yaw damping). The surge drag `Cd, S`, the
//! linear yaw damping `gamma` and the water's density `rho` are the gait's common
//! parameters, as in the paper's model. Derivation: `docs/planar.md`.
//!
//! The paper gives no mass or shape. The presets are therefore estimates, each
//! value with where it comes from ([`BodyPreset::sources`]): a neutrally buoyant
//! prolate spheroid whose half-length is the gait preset's `c` (O′ to the tail
//! base) and whose wetted area is the preset's `S`; its mass and yaw inertia as a
//! uniform solid, its added masses by Lamb's coefficients, its lateral area the
//! side view, the lift slope by slender-wing theory, the quadratic yaw damping from
//! the cross-flow drag along its length ([`spheroid`]).

use std::f64::consts::PI;

use crate::gait::{ParamError, ParamSpec};

/// The body's parameters, in the order of [`PARAMETERS`].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Body {
    /// Mass `M` (kg).
    #[serde(rename = "M")]
    pub mass: f64,
    /// Yaw moment of inertia `J` about O′ (kg·m²).
    #[serde(rename = "J")]
    pub inertia: f64,
    /// Added mass in sway (across the heading, along x′), `m_x` (kg).
    pub m_x: f64,
    /// Added mass in surge (along the heading), `m_z` (kg).
    pub m_z: f64,
    /// Added moment of inertia in yaw, `J_a` (kg·m²).
    #[serde(rename = "J_a")]
    pub j_a: f64,
    /// Lateral (side-view) area `S_lat` (m²).
    #[serde(rename = "S_lat")]
    pub s_lat: f64,
    /// Cross-flow drag coefficient `C_lat` (on `S_lat`).
    #[serde(rename = "C_lat")]
    pub c_lat: f64,
    /// Lift slope `C_L` (per radian of drift, on `S_lat`).
    #[serde(rename = "C_L")]
    pub c_l: f64,
    /// Quadratic yaw damping `C_M` (N·m·s²): the moment `−C_M ω1|ω1|`.
    #[serde(rename = "C_M")]
    pub c_m: f64,
}

/// Number of body parameters.
pub const NPARAMS: usize = 9;

/// The body parameters (names as in `--set`, SI units, ranges).
pub const PARAMETERS: [ParamSpec; NPARAMS] = [
    ParamSpec { name: "M", unit: "kg", default: 0.14, min: 1e-5, max: 1e4, description: "mass of the body" },
    ParamSpec {
        name: "J",
        unit: "kg*m^2",
        default: 1e-4,
        min: 1e-12,
        max: 1e3,
        description: "yaw moment of inertia about O' (enters stability and the time domain, not the steady turn)",
    },
    ParamSpec {
        name: "m_x",
        unit: "kg",
        default: 0.1,
        min: 0.0,
        max: 1e4,
        description: "added mass of the body in sway (across the heading)",
    },
    ParamSpec {
        name: "m_z",
        unit: "kg",
        default: 0.03,
        min: 0.0,
        max: 1e4,
        description: "added mass of the body in surge (along the heading)",
    },
    ParamSpec {
        name: "J_a",
        unit: "kg*m^2",
        default: 1e-5,
        min: 0.0,
        max: 1e3,
        description: "added moment of inertia of the body in yaw",
    },
    ParamSpec {
        name: "S_lat",
        unit: "m^2",
        default: 0.004,
        min: 0.0,
        max: 100.0,
        description: "lateral (side-view) area of the body",
    },
    ParamSpec {
        name: "C_lat",
        unit: "1",
        default: 1.2,
        min: 0.0,
        max: 1e9,
        description: "cross-flow drag coefficient: lateral drag 1/2 rho S_lat C_lat u|u|",
    },
    ParamSpec {
        name: "C_L",
        unit: "1/rad",
        default: 1.0,
        min: 0.0,
        max: 1e3,
        description: "lift slope of a drift angle: lateral force 1/2 rho S_lat C_L |v| u",
    },
    ParamSpec {
        name: "C_M",
        unit: "N*m*s^2",
        default: 0.0,
        min: 0.0,
        max: 1e3,
        description: "quadratic yaw damping: moment C_M w1|w1| against the turn",
    },
];

impl Body {
    /// From values in the order of [`PARAMETERS`].
    pub fn from_values(v: &[f64]) -> Body {
        Body {
            mass: v[0],
            inertia: v[1],
            m_x: v[2],
            m_z: v[3],
            j_a: v[4],
            s_lat: v[5],
            c_lat: v[6],
            c_l: v[7],
            c_m: v[8],
        }
    }

    /// The values in the order of [`PARAMETERS`].
    pub fn values(&self) -> [f64; NPARAMS] {
        [self.mass, self.inertia, self.m_x, self.m_z, self.j_a, self.s_lat, self.c_lat, self.c_l, self.c_m]
    }

    /// Check every value against its declared range (finite, non-negative, `M`, `J` positive).
    pub fn check(&self) -> Result<(), ParamError> {
        for (i, x) in self.values().iter().enumerate() {
            check(i, *x)?;
        }
        Ok(())
    }
}

/// Check value `x` of body parameter `i` against its range.
pub fn check(i: usize, x: f64) -> Result<(), ParamError> {
    let p = &PARAMETERS[i];
    if !x.is_finite() || x < p.min || x > p.max {
        return Err(ParamError::OutOfRange {
            key: p.name.into(),
            value: x,
            unit: p.unit.into(),
            min: p.min,
            max: p.max,
        });
    }
    Ok(())
}

/// Lamb's added-mass coefficients of a prolate spheroid of eccentricity `e`
/// (Lamb, *Hydrodynamics*, 6th ed. 1932, §373; tabulated in Newman, *Marine
/// Hydrodynamics*, 1977, §4.13): `(k1, k2, k')` for motion along the axis, across
/// it, and rotation about a transverse axis, each relative to the displaced
/// fluid's mass or moment of inertia.
pub fn lamb_coefficients(e: f64) -> (f64, f64, f64) {
    if e < 1e-4 {
        // a sphere: 1/2 along and across, no rotational added inertia
        return (0.5, 0.5, 0.0);
    }
    let e2 = e * e;
    let l = ((1.0 + e) / (1.0 - e)).ln();
    let alpha0 = 2.0 * (1.0 - e2) / (e2 * e) * (0.5 * l - e);
    let beta0 = 1.0 / e2 - (1.0 - e2) / (2.0 * e2 * e) * l;
    let k1 = alpha0 / (2.0 - alpha0);
    let k2 = beta0 / (2.0 - beta0);
    let kr = e2 * e2 * (beta0 - alpha0) / ((2.0 - e2) * (2.0 * e2 - (2.0 - e2) * (beta0 - alpha0)));
    (k1, k2, kr)
}

/// Wetted area of a prolate spheroid of semi-axes `a ≥ b`.
pub fn spheroid_area(a: f64, b: f64) -> f64 {
    if a <= b * (1.0 + 1e-12) {
        return 4.0 * PI * b * b;
    }
    let e = (1.0 - (b / a) * (b / a)).sqrt();
    2.0 * PI * b * b * (1.0 + a / (b * e) * e.asin())
}

/// The body of a neutrally buoyant prolate spheroid of length `length` and
/// diameter `diameter` (`length ≥ diameter`) in water of density `rho`, with the
/// cross-flow drag coefficient `c_lat`:
///
/// * `M = ρV`, `V = (4/3)π a b²`; `J = M(a² + b²)/5` (a uniform solid);
/// * `m_z = k1 ρV`, `m_x = k2 ρV`, `J_a = k' ρV(a² + b²)/5` ([`lamb_coefficients`]);
/// * `S_lat = π a b` (the side view);
/// * `C_L = 2b/a`: slender-wing theory's lift slope `(π/2)·AR` (R. T. Jones, NACA
///   Report 835, 1946) of the side view as a wing of span `2b`, `AR = (2b)²/S_lat`;
/// * `C_M = 0`: the paper's linear damping `γ` is the body's (identified) yaw
///   damping already; a quadratic part on top would count it twice. The cross-flow
///   estimate of a quadratic yaw damping, for a model without `γ`, is
///   [`cross_flow_yaw_damping`].
pub fn spheroid(length: f64, diameter: f64, rho: f64, c_lat: f64) -> Body {
    let (a, b) = (0.5 * length, 0.5 * diameter);
    let e = if a > b { (1.0 - (b / a) * (b / a)).sqrt() } else { 0.0 };
    let (k1, k2, kr) = lamb_coefficients(e);
    let volume = 4.0 / 3.0 * PI * a * b * b;
    let mass = rho * volume;
    let inertia = mass * (a * a + b * b) / 5.0;
    Body {
        mass,
        inertia,
        m_x: k2 * mass,
        m_z: k1 * mass,
        j_a: kr * inertia,
        s_lat: PI * a * b,
        c_lat,
        c_l: 2.0 * b / a,
        c_m: 0.0,
    }
}

/// The quadratic yaw damping of a spheroid's cross-flow drag, `(4/15) ρ C_lat b a⁴`:
/// the drag of the local section, height `2b√(1 − ξ²/a²)`, at the lateral speed
/// `ω1 ξ` of each station `ξ`, integrated into a moment about the centre.
pub fn cross_flow_yaw_damping(length: f64, diameter: f64, rho: f64, c_lat: f64) -> f64 {
    let (a, b) = (0.5 * length, 0.5 * diameter);
    4.0 / 15.0 * rho * c_lat * b * a.powi(4)
}

/// The diameter of the prolate spheroid of length `length` whose wetted area is
/// `area` (bisection; `None` if even a sphere of that length is smaller).
pub fn diameter_for_area(length: f64, area: f64) -> Option<f64> {
    let a = 0.5 * length;
    if !(area > 0.0 && a > 0.0) || spheroid_area(a, a) < area {
        return None;
    }
    let (mut lo, mut hi) = (0.0, a);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if spheroid_area(a, mid) < area {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(lo + hi)
}

/// The cross-flow drag coefficient of the presets: a circular cylinder across a
/// subcritical flow (Hoerner, *Fluid-Dynamic Drag*, 1965, ch. 3: about 1.2).
pub const CROSS_FLOW_DRAG: f64 = 1.2;

/// A named body with the source of each value.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyPreset {
    /// Name (`--body-preset`); the gait preset of the same name uses it.
    pub name: &'static str,
    /// One line of description.
    pub description: String,
    /// The shape every value is estimated from.
    pub shape: String,
    /// The body.
    pub body: Body,
    /// Where each value comes from, in the order of [`PARAMETERS`].
    pub sources: [String; NPARAMS],
}

fn spheroid_preset(name: &'static str, what: &str, c: f64, area: f64, rho: f64) -> BodyPreset {
    let length = 2.0 * c;
    let diameter = diameter_for_area(length, area).expect("the preset's area is that of a spheroid");
    let body = spheroid(length, diameter, rho, CROSS_FLOW_DRAG);
    let shape = format!(
        "a prolate spheroid {:.1} cm x {:.2} cm: half-length c = {c} m and wetted area S = {area} m^2 of {what}",
        100.0 * length,
        100.0 * diameter
    );
    let sources = [
        "spheroid, neutrally buoyant: M = rho V".to_string(),
        "spheroid, uniform solid: J = M (a^2 + b^2)/5".to_string(),
        format!("spheroid: Lamb's transverse coefficient k2 = {:.4}", body.m_x / body.mass),
        format!("spheroid: Lamb's longitudinal coefficient k1 = {:.4}", body.m_z / body.mass),
        format!("spheroid: Lamb's rotational coefficient k' = {:.4}", body.j_a / body.inertia),
        "spheroid: side view pi a b".to_string(),
        "circular cylinder in subcritical cross-flow (Hoerner 1965)".to_string(),
        "spheroid: slender-wing lift slope (pi/2) AR = 2b/a (Jones 1946)".to_string(),
        "none: the paper's linear gamma is the body's yaw damping already".to_string(),
    ];
    BodyPreset { name, description: format!("{what}, as a spheroid (every value an estimate)"), shape, body, sources }
}

/// The body presets, one per gait preset of the paper.
pub fn presets() -> &'static [BodyPreset] {
    static PRESETS: std::sync::OnceLock<Vec<BodyPreset>> = std::sync::OnceLock::new();
    PRESETS.get_or_init(|| {
        vec![
            spheroid_preset("tan2010-exp", "the robot of Tan et al., section IV", 0.047, 0.014, 1000.0),
            spheroid_preset("tan2010-sim", "the simulation of Tan et al., section III", 0.07, 0.01, 1000.0),
        ]
    })
}

/// The body preset `name`, or an error listing the presets.
pub fn preset(name: &str) -> Result<&'static BodyPreset, ParamError> {
    presets().iter().find(|p| p.name == name).ok_or_else(|| ParamError::UnknownPreset {
        gait: "planar body".into(),
        name: name.into(),
        choices: presets().iter().map(|p| p.name).collect::<Vec<_>>().join(", "),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lamb_coefficients_have_their_limits() {
        // a sphere: 1/2, 1/2; a slender spheroid: along -> 0, across -> 1, rotation -> 1
        let (k1, k2, kr) = lamb_coefficients(1e-3);
        assert!((k1 - 0.5).abs() < 1e-5 && (k2 - 0.5).abs() < 1e-5 && kr.abs() < 1e-5, "{k1} {k2} {kr}");
        let (k1, k2, kr) = lamb_coefficients((1.0f64 - 1e-4).sqrt());
        assert!(k1 < 1e-3 && k2 > 0.99 && kr > 0.98, "{k1} {k2} {kr}");
        // Lamb's table (Hydrodynamics §373) at a/b = 2, 5, 10, to its three decimals
        for (ratio, want) in [(2.0, [0.210, 0.704, 0.240]), (5.0, [0.059, 0.894, 0.700]), (10.0, [0.021, 0.960, 0.883])]
        {
            let e = (1.0f64 - 1.0 / (ratio * ratio)).sqrt();
            let (k1, k2, kr) = lamb_coefficients(e);
            for (got, want) in [k1, k2, kr].iter().zip(want) {
                assert!((got - want).abs() <= 6e-4, "a/b = {ratio}: {got} vs {want}");
            }
        }
    }

    #[test]
    fn the_preset_spheroids_have_the_papers_area() {
        for p in presets() {
            let b = &p.body;
            assert!(b.check().is_ok(), "{}", p.name);
            let a = (b.s_lat / PI) / (b.c_l / 2.0); // a b = S_lat/pi, b/a = C_L/2
            let a = a.sqrt();
            let bb = a * b.c_l / 2.0;
            let area = spheroid_area(a, bb);
            let want = if p.name == "tan2010-exp" { 0.014 } else { 0.01 };
            assert!((area - want).abs() <= 1e-12 * want, "{}: {area}", p.name);
        }
    }
}
