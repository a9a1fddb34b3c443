//! Gait descriptions as the runtime sees them (generated from `gaits/*.toml`),
//! and parameter vectors built from presets and `KEY=VALUE` settings.

use crate::quadrature::{GaussRule, PeriodicRule};

/// A parameter of a gait.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParamSpec {
    /// Identifier (`--set NAME=...`).
    pub name: &'static str,
    /// SI unit (`rad` for angles).
    pub unit: &'static str,
    /// Default value (SI).
    pub default: f64,
    /// Inclusive lower bound (SI).
    pub min: f64,
    /// Inclusive upper bound (SI).
    pub max: f64,
    /// One line of description.
    pub description: &'static str,
}

/// A named set of parameter values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PresetSpec {
    /// Preset name.
    pub name: &'static str,
    /// One line of description.
    pub description: &'static str,
    /// One value per parameter, in the gait's parameter order.
    pub values: &'static [f64],
}

/// The monomials of the instantaneous force, moment and lateral force, in the order
/// of their coefficients in each group of [`GaitSpec::instantaneous_with`] (`u` the
/// body's lateral velocity, the dots time derivatives).
pub const INSTANT_MONOMIALS: [&str; INSTANT_TERMS] =
    ["1", "w1", "w1^2", "v", "w1*v", "v^2", "vdot", "w1dot", "u", "w1*u", "v*u", "u^2", "udot"];

/// Coefficients per group (force, moment, lateral force) of the instantaneous forces.
pub const INSTANT_TERMS: usize = 13;

/// The instantaneous forces' coefficients: three groups.
pub const INSTANT_LEN: usize = 3 * INSTANT_TERMS;

/// The leading coefficients of each group that a body without sideslip uses
/// (`1, w1, w1², v, w1·v, v², dv/dt, dw1/dt`).
pub const INSTANT_PLAIN: usize = 8;

/// The monomials of the planar body's averaged balances, in the order of the ten
/// coefficients of each balance in [`GaitSpec::planar`] (`u` the lateral velocity).
pub const PLANAR_MONOMIALS: [&str; PLANAR_TERMS] = ["1", "w1", "w1^2", "v", "w1*v", "v^2", "u", "w1*u", "v*u", "u^2"];

/// Coefficients per balance (surge, yaw, sway) of the planar body's averages.
pub const PLANAR_TERMS: usize = 10;

/// What [`GaitSpec::planar`] returns: the 3 × 10 averaged coefficients, then the
/// 3 × 3 mean added mass of the tail.
pub const PLANAR_LEN: usize = 3 * PLANAR_TERMS + 9;

/// The generated bandwidths `[time, tail]` of a gait at a parameter vector.
pub type BandwidthFn = fn(&[f64]) -> [f64; 2];

/// A built-in gait: its declaration and its generated coefficient functions.
#[derive(Debug, Clone, Copy)]
pub struct GaitSpec {
    /// Gait name (`--gait NAME`).
    pub name: &'static str,
    /// One line of description.
    pub description: &'static str,
    /// Parameters, in order (common body parameters first).
    pub parameters: &'static [ParamSpec],
    /// Presets.
    pub presets: &'static [PresetSpec],
    /// Nodes of the built-in periodic rule.
    pub time_nodes: usize,
    /// Whether the integrands are symmetric about the quarter period and the time rules folded.
    pub time_folded: bool,
    /// Nodes of the built-in Gauss–Legendre rule (0 if the tail integrals are closed-form).
    pub arc_nodes: usize,
    /// Whether the centreline is a tangent angle not affine in `a`, integrated at the
    /// tail nodes, on a composite rule sized by [`crate::quadrature::nested_size`]).
    pub nested: bool,
    /// The generated coefficients with the built-in rules; the slice must have one value per parameter.
    pub coefficients: fn(&[f64]) -> [f64; 12],
    /// The generated coefficients with caller-supplied rules (convergence studies).
    pub coefficients_with: fn(&[f64], &PeriodicRule<'_>, &GaussRule<'_>) -> [f64; 12],
    /// The instantaneous force along the heading, moment about O′ and lateral force
    /// along x′, `(2/m)·F`, `(2/m)·τ` and `(2/m)·F_x` of the tail alone on a body that
    /// may slip sideways at `u`, as the coefficients `[c0..c12, C0..C12, L0..L12]`
    /// of [`INSTANT_MONOMIALS`], summed over the given time rule with its weights
    /// (a one-node rule of weight 1 gives the values at its phase). Without sideslip
    /// the first [`INSTANT_PLAIN`] of each group.
    pub instantaneous_with: fn(&[f64], &PeriodicRule<'_>, &GaussRule<'_>) -> [f64; INSTANT_LEN],
    /// The period averages at constant `(ω1, v, u)` of the tail's `(2/m)·F_z`, `(2/m)·τ`
    /// and `(2/m)·F_x` on a body that may slip sideways (tail only), as
    /// `[F0..F9, G0..G9, L0..L9]` of [`PLANAR_MONOMIALS`], then the tail's mean
    /// added mass `[Fu, Fv, Fw, Gu, Gv, Gw, Lu, Lv, Lw]` (per balance, the averaged
    /// coefficients of `u̇, v̇, ω̇1`), with the rules [`GaitSpec::coefficients`] uses.
    pub planar: fn(&[f64]) -> [f64; PLANAR_LEN],
    /// [`GaitSpec::planar`] with caller-supplied rules (convergence studies).
    pub planar_with: fn(&[f64], &PeriodicRule<'_>, &GaussRule<'_>) -> [f64; PLANAR_LEN],
    /// For gaits whose rules are sized per parameter point (tangent-angle tails): the
    /// bandwidths `[time, tail]` from which [`GaitSpec::coefficients`] sizes its rules.
    pub bandwidths: Option<BandwidthFn>,
    /// For gaits whose shape is computed at run time (a tabulated angle, as the fin's):
    /// whether it exists at a parameter vector, and why not (the coefficient functions
    /// could only return NaN). `None`: the shape is an expression, always there.
    pub shape_check: Option<ShapeCheckFn>,
    /// What else the gait computes at a parameter point besides its coefficients (the
    /// fin's shaft torque, power and curvature): the quantities `design --limit` bounds.
    /// Empty for the generated gaits.
    pub outputs: &'static [OutputSpec],
}

/// [`GaitSpec::shape_check`]: `Err` says why the shape does not exist at the values.
pub type ShapeCheckFn = fn(&[f64]) -> Result<(), String>;

/// A quantity a gait computes at a parameter point ([`GaitSpec::outputs`]).
#[derive(Debug, Clone, Copy)]
pub struct OutputSpec {
    /// Its name (`--limit NAME=MAX`).
    pub name: &'static str,
    /// Its SI unit.
    pub unit: &'static str,
    /// One line of description.
    pub description: &'static str,
    /// Its value at a parameter vector of the gait (`None` where the gait's shape does
    /// not exist there).
    pub value: fn(&[f64]) -> Option<f64>,
}

/// Errors in choosing a gait or its parameters.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParamError {
    /// No gait of that name.
    #[error("unknown gait `{name}`; the gaits are: {choices}")]
    UnknownGait {
        /// What was asked for.
        name: String,
        /// The valid names, comma separated.
        choices: String,
    },
    /// No preset of that name.
    #[error("unknown preset `{name}` for gait `{gait}`; the presets are: {choices}")]
    UnknownPreset {
        /// Gait.
        gait: String,
        /// What was asked for.
        name: String,
        /// The valid names.
        choices: String,
    },
    /// No parameter of that name.
    #[error("unknown parameter `{name}` for gait `{gait}`; its parameters are: {choices}")]
    UnknownParameter {
        /// Gait.
        gait: String,
        /// What was asked for.
        name: String,
        /// The valid names.
        choices: String,
    },
    /// A setting is not `KEY=VALUE`.
    #[error("`{text}` is not KEY=VALUE (for example theta_b=20deg)")]
    NotKeyValue {
        /// The text.
        text: String,
    },
    /// A value is not a finite number.
    #[error("`{key}`: {message}")]
    BadNumber {
        /// Parameter.
        key: String,
        /// What is wrong.
        message: String,
    },
    /// A value is outside the gait's declared range.
    #[error("`{key}` = {value} {unit} is outside its range [{min}, {max}] {unit}")]
    OutOfRange {
        /// Parameter.
        key: String,
        /// Value (SI).
        value: f64,
        /// Unit.
        unit: String,
        /// Lower bound.
        min: f64,
        /// Upper bound.
        max: f64,
    },
}

pub use crate::units::parse_value;

impl GaitSpec {
    /// The output named `name` ([`GaitSpec::outputs`]).
    pub fn output(&self, name: &str) -> Option<&'static OutputSpec> {
        self.outputs.iter().find(|o| o.name == name)
    }

    /// The `n`-node time rule for this gait's coefficient functions: folded
    /// ([`crate::quadrature::periodic_folded`]) when the integrands allow it.
    pub fn time_rule(&self, n: usize) -> crate::quadrature::OwnedPeriodicRule {
        if self.time_folded {
            crate::quadrature::periodic_folded(n)
        } else {
            crate::quadrature::periodic(n)
        }
    }

    /// Sizes `(time nodes, tail nodes)` of the rules [`GaitSpec::coefficients`] uses at
    /// `values`: sized by the bandwidths where the gait has them, else the built-in sizes
    /// (a nested tail's tail nodes over all its panels).
    pub fn rule_sizes(&self, values: &[f64]) -> (usize, usize) {
        match self.bandwidths {
            Some(f) => {
                let [time, tail] = f(values);
                let gauss = if self.nested {
                    let (m, panels) = crate::quadrature::nested_size(tail);
                    m * panels
                } else {
                    crate::quadrature::gauss_size(tail)
                };
                (crate::quadrature::periodic_size(time), gauss)
            }
            None => (self.time_nodes, self.arc_nodes),
        }
    }

    /// The tail rule [`GaitSpec::coefficients`] uses at `values` (sized by the tail
    /// bandwidth where the gait has one, a composite rule for a nested tail, else
    /// the built-in rule; empty when the tail integrals are in closed form).
    pub fn tail_rule(&self, values: &[f64]) -> crate::quadrature::OwnedGaussRule {
        match self.bandwidths {
            Some(f) => {
                let tail = f(values)[1];
                if self.nested {
                    crate::quadrature::nested_gauss_for(tail).clone()
                } else {
                    crate::quadrature::gauss_for(tail).clone()
                }
            }
            None if self.arc_nodes > 0 => crate::quadrature::gauss_legendre(self.arc_nodes),
            None => crate::quadrature::OwnedGaussRule { node: vec![], weight: vec![], panels: 1 },
        }
    }

    /// Sign of the gait's bias at `values`: that of the first non-zero parameter whose
    /// name ends in `_b` (0 if there is none: a gait without bias, or every bias zero).
    pub fn bias_sign(&self, values: &[f64]) -> f64 {
        self.parameters
            .iter()
            .zip(values)
            .find(|(p, v)| p.name.ends_with("_b") && **v != 0.0)
            .map_or(0.0, |(_, v)| v.signum())
    }

    /// The parameter index of `name`.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.parameters.iter().position(|p| p.name == name)
    }

    /// The parameter index of `name`, or an error listing the valid names.
    pub fn require(&self, name: &str) -> Result<usize, ParamError> {
        self.index(name).ok_or_else(|| ParamError::UnknownParameter {
            gait: self.name.into(),
            name: name.into(),
            choices: self.parameters.iter().map(|p| p.name).collect::<Vec<_>>().join(", "),
        })
    }

    /// The default parameter vector.
    pub fn defaults(&self) -> Vec<f64> {
        self.parameters.iter().map(|p| p.default).collect()
    }

    /// The parameter vector of a preset.
    pub fn preset(&self, name: &str) -> Result<Vec<f64>, ParamError> {
        self.presets.iter().find(|p| p.name == name).map(|p| p.values.to_vec()).ok_or_else(|| {
            ParamError::UnknownPreset {
                gait: self.name.into(),
                name: name.into(),
                choices: self.presets.iter().map(|p| p.name).collect::<Vec<_>>().join(", "),
            }
        })
    }

    /// Apply one `KEY=VALUE` setting to a parameter vector, checking the declared range.
    pub fn set(&self, values: &mut [f64], setting: &str) -> Result<(), ParamError> {
        let (key, val) = setting.split_once('=').ok_or_else(|| ParamError::NotKeyValue { text: setting.into() })?;
        let key = key.trim();
        let i = self.require(key)?;
        let x = parse_value(val).map_err(|message| ParamError::BadNumber { key: key.into(), message })?;
        self.check(i, x)?;
        values[i] = x;
        Ok(())
    }

    /// Check that value `x` of parameter `i` is within its declared range.
    pub fn check(&self, i: usize, x: f64) -> Result<(), ParamError> {
        let p = &self.parameters[i];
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
}

/// The built-in gaits, in name order: the generated ones and the gait `fin`, whose
/// tabulated angle the run time supplies ([`crate::fin_gait`]).
pub fn gaits() -> &'static [GaitSpec] {
    static ALL: std::sync::LazyLock<Vec<GaitSpec>> = std::sync::LazyLock::new(|| {
        let mut all = crate::generated::GAITS.to_vec();
        all.push(*crate::fin_gait::SPEC);
        all.sort_by_key(|g| g.name);
        all
    });
    &ALL
}

/// Look up a built-in gait by name.
pub fn find(name: &str) -> Result<&'static GaitSpec, ParamError> {
    gaits().iter().find(|g| g.name == name).ok_or_else(|| ParamError::UnknownGait {
        name: name.into(),
        choices: gaits().iter().map(|g| g.name).collect::<Vec<_>>().join(", "),
    })
}
