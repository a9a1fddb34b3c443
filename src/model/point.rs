//! The model every command works with: a gait, with the paper's body (O′ moves
//! along its heading: no sideslip) or the free planar body, and the one parameter
//! vector that goes with it — the gait's parameters, followed, for the planar body,
//! by the body's ([`crate::body::PARAMETERS`]). Sweeps, fits and designs vary,
//! free and check body parameters exactly as gait parameters.

use fishturn_solver::SolveError;

use crate::body::{self, Body};
use crate::gait::{parse_value, GaitSpec, ParamError, ParamSpec};
use crate::turns::Report;

/// Which body the gait drives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BodyModel {
    /// The paper's: O′ moves along its heading (no sideslip), the steady turn from
    /// the two balances of eqs. 11 and 14.
    Paper,
    /// The free planar body: sideslip as a third unknown, Kirchhoff's equations with
    /// the body's added masses, cross-flow drag, lift and yaw damping ([`crate::planar`]).
    Planar,
}

impl BodyModel {
    /// The name used on the command line and in Python (`paper`, `planar`).
    pub fn as_str(self) -> &'static str {
        match self {
            BodyModel::Paper => "paper",
            BodyModel::Planar => "planar",
        }
    }

    /// From its name.
    pub fn parse(name: &str) -> Result<BodyModel, String> {
        match name {
            "paper" => Ok(BodyModel::Paper),
            "planar" => Ok(BodyModel::Planar),
            other => Err(format!("unknown body `{other}`; the bodies are: paper (no sideslip), planar (sideslip)")),
        }
    }
}

/// A gait and the body it drives, with their parameters.
#[derive(Debug, Clone)]
pub struct Model {
    /// The gait.
    pub gait: &'static GaitSpec,
    /// The body model.
    pub body: BodyModel,
    /// Every parameter: the gait's, then (planar body) the body's.
    pub parameters: Vec<ParamSpec>,
}

/// The setting that shapes the planar body as a prolate spheroid:
/// `spheroid=LENGTHxDIAMETER` (metres).
pub const SPHEROID_KEY: &str = "spheroid";

impl Model {
    /// Gait `g` with `body`.
    pub fn new(gait: &'static GaitSpec, body: BodyModel) -> Model {
        let mut parameters = gait.parameters.to_vec();
        if body == BodyModel::Planar {
            parameters.extend(body::PARAMETERS);
        }
        Model { gait, body, parameters }
    }

    /// The paper's model of gait `g`.
    pub fn paper(gait: &'static GaitSpec) -> Model {
        Model::new(gait, BodyModel::Paper)
    }

    /// The free planar body driven by gait `g`.
    pub fn planar(gait: &'static GaitSpec) -> Model {
        Model::new(gait, BodyModel::Planar)
    }

    /// Whether the body is the free planar one.
    pub fn is_planar(&self) -> bool {
        self.body == BodyModel::Planar
    }

    /// The parameter index of `name`.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.parameters.iter().position(|p| p.name == name)
    }

    /// The parameter index of `name`, or an error listing the valid names (and
    /// saying so when `name` is a body parameter of the planar body only).
    pub fn require(&self, name: &str) -> Result<usize, ParamError> {
        self.index(name).ok_or_else(|| {
            let is_body = body::PARAMETERS.iter().any(|p| p.name == name) || name == SPHEROID_KEY;
            ParamError::UnknownParameter {
                gait: if is_body {
                    format!("{} with the paper's body (`{name}` needs --body planar)", self.gait.name)
                } else {
                    self.gait.name.into()
                },
                name: name.into(),
                choices: self.parameters.iter().map(|p| p.name).collect::<Vec<_>>().join(", "),
            }
        })
    }

    /// Check value `x` of parameter `i` against its declared range.
    pub fn check(&self, i: usize, x: f64) -> Result<(), ParamError> {
        let n = self.gait.parameters.len();
        if i < n {
            self.gait.check(i, x)
        } else {
            body::check(i - n, x)
        }
    }

    /// The parameter vector of gait preset `preset`, with (planar body) the body
    /// preset `body_preset` (default: the one named as the gait preset).
    pub fn point(&self, preset: &str, body_preset: Option<&str>) -> Result<Vec<f64>, ParamError> {
        let mut v = self.gait.preset(preset)?;
        if self.is_planar() {
            v.extend(body::preset(body_preset.unwrap_or(preset))?.body.values());
        }
        Ok(v)
    }

    /// Apply one `KEY=VALUE` setting, checking the declared range; for the planar
    /// body `spheroid=LENGTHxDIAMETER` sets the mass, inertia, added masses, lateral
    /// area and lift slope of that spheroid ([`body::spheroid`], with the current
    /// `rho`; `C_lat` and `C_M` are kept).
    pub fn set(&self, values: &mut [f64], setting: &str) -> Result<(), ParamError> {
        let (key, val) = setting.split_once('=').ok_or_else(|| ParamError::NotKeyValue { text: setting.into() })?;
        let key = key.trim();
        if key == SPHEROID_KEY && self.is_planar() {
            let bad = |message: String| ParamError::BadNumber { key: key.into(), message };
            let (l, d) = val
                .split_once(['x', 'X'])
                .ok_or_else(|| bad(format!("`{val}` is not LENGTHxDIAMETER (for example 0.16x0.05, metres)")))?;
            let (l, d) = (parse_value(l).map_err(bad)?, parse_value(d).map_err(bad)?);
            if !(l.is_finite() && d.is_finite() && d > 0.0 && l >= d) {
                return Err(bad(format!("length {l} and diameter {d} must be finite with length >= diameter > 0")));
            }
            let rho = values[self.gait.index("rho").expect("a common parameter")];
            let n = self.gait.parameters.len();
            let c_lat = values[n + 6];
            let b = body::spheroid(l, d, rho, c_lat);
            for (k, x) in b.values().iter().enumerate() {
                // C_lat (6) and C_M (8) are kept; every other value is the spheroid's
                if k != 6 && k != 8 {
                    self.check(n + k, *x)?;
                    values[n + k] = *x;
                }
            }
            return Ok(());
        }
        let i = self.require(key)?;
        let x = parse_value(val).map_err(|message| ParamError::BadNumber { key: key.into(), message })?;
        self.check(i, x)?;
        values[i] = x;
        Ok(())
    }

    /// Whether the gait's shape exists at `values` ([`GaitSpec::shape_check`]: the
    /// gait `fin`'s periodic response; callers check before any work).
    pub fn check_shape(&self, values: &[f64]) -> Result<(), String> {
        self.gait.shape_check.map_or(Ok(()), |check| check(self.gait_values(values)))
    }

    /// The gait's part of a parameter vector.
    pub fn gait_values<'a>(&self, values: &'a [f64]) -> &'a [f64] {
        &values[..self.gait.parameters.len()]
    }

    /// The planar body of a parameter vector (`None` for the paper's body).
    pub fn body_of(&self, values: &[f64]) -> Option<Body> {
        self.is_planar().then(|| Body::from_values(&values[self.gait.parameters.len()..]))
    }

    /// Every steady turn at `values` (one value per parameter of [`Model::parameters`]).
    pub fn turns(&self, values: &[f64]) -> Result<Report, SolveError> {
        let g = self.gait_values(values);
        match self.body_of(values) {
            None => crate::turns::gait_turns(self.gait, g),
            Some(b) => crate::planar::gait_turns(self.gait, g, &b),
        }
    }
}
