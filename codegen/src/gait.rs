//! Gait files: the TOML description of a tail gait (see `docs/gait-format.md`).
//!
//! A gait file names the gait, declares its parameters (unit, default, allowed
//! range), its periodic time functions of the phase `s = omega0*t`, and the tail
//! centreline in the body frame, either in closed form `x(a), z(a)` or as a
//! tangent angle `phi(a)` integrated from the tail base `(0, -c)`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;
use toml::Spanned;

use crate::error::{CodegenError, Located};

/// A number as written in a gait file: a bare SI number, or a string with an
/// optional `deg` / `rad` suffix (`"20deg"`, `"0.3rad"`, `"1e-3"`).
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub enum RawValue {
    /// A plain TOML number.
    Number(f64),
    /// A string, possibly with a unit suffix.
    Text(String),
}

impl RawValue {
    /// The value in SI units (angles in radians).
    pub fn to_si(&self) -> Result<f64, String> {
        match self {
            RawValue::Number(x) => Ok(*x),
            RawValue::Text(s) => parse_si(s),
        }
    }
}

pub use crate::units::parse_value as parse_si;

/// A parameter as declared in a gait file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawParameter {
    /// Identifier used in expressions and on the command line.
    pub name: Spanned<String>,
    /// SI unit, as text (`m`, `rad`, `1/m`, `1` for dimensionless).
    pub unit: Option<Spanned<String>>,
    /// Default value.
    pub default: Option<Spanned<RawValue>>,
    /// Allowed range `[min, max]`, inclusive.
    pub range: Option<Spanned<Vec<RawValue>>>,
    /// One line of description.
    #[serde(default)]
    pub description: String,
}

/// A preset: named values for some parameters.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawPreset {
    /// One line of description (only in `common.toml`).
    #[serde(default)]
    pub description: String,
    /// Parameter values.
    pub values: Spanned<BTreeMap<String, RawValue>>,
}

/// One rigid-or-curved piece of a piecewise centreline, with its own arc length `a` from its start.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSegment {
    /// Length of the segment.
    pub length: Spanned<String>,
    /// Body-frame x'(a, t), `a` measured from the segment's start.
    pub x: Spanned<String>,
    /// Body-frame z'(a, t).
    pub z: Spanned<String>,
}

/// The centreline section.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawCentreline {
    /// Length of the tail (an expression in the parameters); not with `segment`.
    pub length: Option<Spanned<String>>,
    /// Piecewise closed form: segments joined end to start.
    pub segment: Option<Vec<RawSegment>>,
    /// Closed-form body-frame x'(a, t).
    pub x: Option<Spanned<String>>,
    /// Closed-form body-frame z'(a, t).
    pub z: Option<Spanned<String>>,
    /// Tangent angle phi(a, t), measured like the rigid tail's theta.
    pub tangent: Option<Spanned<String>>,
    /// A tangent angle tabulated at run time (`tabulated = true`): the emitted
    /// functions take `phi`, `dphi/ds`, `d²phi/ds²` at the nodes of a caller's rule.
    pub tabulated: Option<bool>,
}

/// A gait file as read from disk, before validation.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawGait {
    /// Gait name (`--gait NAME`).
    pub name: Spanned<String>,
    /// One line of description.
    pub description: String,
    /// Gait-specific parameters.
    #[serde(default, rename = "parameter")]
    pub parameters: Vec<RawParameter>,
    /// Time functions of the phase `s`.
    #[serde(default)]
    pub time: BTreeMap<String, Spanned<String>>,
    /// The centreline.
    pub centreline: RawCentreline,
    /// Presets for this gait's parameters.
    #[serde(default)]
    pub presets: BTreeMap<String, RawPreset>,
    /// Quadrature sizes of the generated code.
    #[serde(default)]
    pub quadrature: RawQuadrature,
}

/// Quadrature sizes, justified by the convergence study (`tests/convergence.rs`).
#[derive(Debug, Clone, Copy, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawQuadrature {
    /// Nodes of the periodic rule over one period.
    pub time: usize,
    /// Gauss–Legendre nodes over the tail (used where the a-integral is not closed-form).
    pub arc: usize,
}

impl Default for RawQuadrature {
    fn default() -> Self {
        RawQuadrature { time: 32, arc: 16 }
    }
}

/// The common file: parameters and presets shared by every gait.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawCommon {
    /// Body and water parameters.
    #[serde(rename = "parameter")]
    pub parameters: Vec<RawParameter>,
    /// Presets of the body parameters.
    #[serde(default)]
    pub presets: BTreeMap<String, RawPreset>,
}

/// A validated parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    /// Identifier.
    pub name: String,
    /// SI unit.
    pub unit: String,
    /// Default value (SI).
    pub default: f64,
    /// Inclusive lower bound (SI).
    pub min: f64,
    /// Inclusive upper bound (SI).
    pub max: f64,
    /// Description.
    pub description: String,
}

/// A validated preset.
#[derive(Debug, Clone, PartialEq)]
pub struct Preset {
    /// Preset name.
    pub name: String,
    /// Description.
    pub description: String,
    /// Values, one per parameter of the gait, in parameter order.
    pub values: Vec<f64>,
}

/// A closed-form piece of the centreline.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// Length of the piece.
    pub length: Located<String>,
    /// x'(a, t), `a` from the piece's start.
    pub x: Located<String>,
    /// z'(a, t).
    pub z: Located<String>,
}

/// How the centreline is given.
#[derive(Debug, Clone, PartialEq)]
pub enum Centreline {
    /// Closed form, in one or more pieces joined end to start.
    ClosedForm(Vec<Segment>),
    /// Tangent angle `phi(a, t)`.
    Tangent(Located<String>),
    /// A tangent angle given at run time at the nodes of a caller's rule (its
    /// values and phase derivatives), not as an expression.
    Tabulated,
}

/// A validated gait description.
#[derive(Debug, Clone, PartialEq)]
pub struct Gait {
    /// The gait file.
    pub path: PathBuf,
    /// Gait name.
    pub name: String,
    /// Description.
    pub description: String,
    /// All parameters: the common ones first, then the gait's own.
    pub parameters: Vec<Parameter>,
    /// Time functions `(name, expression of s)`, in name order.
    pub time: Vec<(String, Located<String>)>,
    /// Tail length expression.
    pub length: Located<String>,
    /// Centreline.
    pub centreline: Centreline,
    /// Presets, each with a value for every parameter.
    pub presets: Vec<Preset>,
    /// Quadrature sizes.
    pub quadrature: RawQuadrature,
}

/// Names with a fixed meaning that a gait may not use as parameter or time-function names.
pub const RESERVED: &[&str] =
    &["a", "s", "sdot", "t", "w1", "v", "m", "omega0", "pi", "sin", "cos", "exp", "log", "sqrt", "sinc"];

/// Prefix of the generator's own symbols (the tail-node quantities of a nested tail).
pub const RESERVED_PREFIX: &str = "tail_";

fn line_of(source: &str, offset: usize) -> usize {
    source[..offset.min(source.len())].matches('\n').count() + 1
}

impl Gait {
    /// Read and validate a gait file together with the common file.
    pub fn load(common_path: &Path, gait_path: &Path) -> Result<Gait, CodegenError> {
        let common_src = read(common_path)?;
        let gait_src = read(gait_path)?;
        Self::from_sources(common_path, &common_src, gait_path, &gait_src)
    }

    /// Validate from already-read sources (the paths are used in messages).
    pub fn from_sources(
        common_path: &Path,
        common_src: &str,
        gait_path: &Path,
        gait_src: &str,
    ) -> Result<Gait, CodegenError> {
        let common: RawCommon = toml::from_str(common_src).map_err(|e| toml_error(common_path, common_src, e))?;
        let raw: RawGait = toml::from_str(gait_src).map_err(|e| toml_error(gait_path, gait_src, e))?;

        let err_at = |path: &Path, src: &str, span: std::ops::Range<usize>, msg: String| CodegenError::Gait {
            file: path.to_path_buf(),
            line: Some(line_of(src, span.start)),
            message: msg,
        };

        let mut parameters = Vec::new();
        for (path, src, list) in [(common_path, common_src, &common.parameters), (gait_path, gait_src, &raw.parameters)]
        {
            for p in list {
                parameters.push(validate_parameter(path, src, p, &parameters)?);
            }
        }

        let name = raw.name.get_ref().clone();
        let stem = gait_path.file_stem().and_then(|s| s.to_str()).unwrap_or_default();
        if name != stem {
            return Err(err_at(
                gait_path,
                gait_src,
                raw.name.span(),
                format!("gait name `{name}` must equal the file name `{stem}` (this keeps gait names unique)"),
            ));
        }
        if !is_identifier(&name.replace('-', "_")) {
            return Err(err_at(
                gait_path,
                gait_src,
                raw.name.span(),
                format!("gait name `{name}` must be a lowercase identifier"),
            ));
        }

        let mut time = Vec::new();
        for (tname, expr) in &raw.time {
            if !is_identifier(tname) || RESERVED.contains(&tname.as_str()) || tname.starts_with(RESERVED_PREFIX) {
                return Err(err_at(
                    gait_path,
                    gait_src,
                    expr.span(),
                    format!("time function name `{tname}` is not allowed (reserved or not an identifier)"),
                ));
            }
            if parameters.iter().any(|p| &p.name == tname) {
                return Err(err_at(
                    gait_path,
                    gait_src,
                    expr.span(),
                    format!("time function `{tname}` has the name of a parameter"),
                ));
            }
            time.push((tname.clone(), located(gait_path, gait_src, expr)));
        }

        let cl = &raw.centreline;
        let centreline_line = |msg: &str| CodegenError::Gait {
            file: gait_path.to_path_buf(),
            line: gait_src.lines().position(|l| l.trim_start().starts_with("[centreline")).map(|i| i + 1),
            message: msg.to_string(),
        };
        let tabulated = cl.tabulated.unwrap_or(false);
        let (length, centreline) =
            match (&cl.length, &cl.x, &cl.z, &cl.tangent, &cl.segment) {
                (Some(len), None, None, None, None) if tabulated => {
                    (located(gait_path, gait_src, len), Centreline::Tabulated)
                }
                _ if tabulated => return Err(centreline_line(
                    "[centreline] with `tabulated = true` takes only `length` (the tangent angle is given at run time)",
                )),
                (Some(len), Some(x), Some(z), None, None) => {
                    let seg = Segment {
                        length: located(gait_path, gait_src, len),
                        x: located(gait_path, gait_src, x),
                        z: located(gait_path, gait_src, z),
                    };
                    (seg.length.clone(), Centreline::ClosedForm(vec![seg]))
                }
                (Some(len), None, None, Some(t), None) => {
                    (located(gait_path, gait_src, len), Centreline::Tangent(located(gait_path, gait_src, t)))
                }
                (None, None, None, None, Some(segs)) if !segs.is_empty() => {
                    let segs: Vec<Segment> = segs
                        .iter()
                        .map(|sg| Segment {
                            length: located(gait_path, gait_src, &sg.length),
                            x: located(gait_path, gait_src, &sg.x),
                            z: located(gait_path, gait_src, &sg.z),
                        })
                        .collect();
                    let total = segs.iter().map(|sg| format!("({})", sg.length.value)).collect::<Vec<_>>().join(" + ");
                    (
                        Located { value: total, file: segs[0].length.file.clone(), line: segs[0].length.line },
                        Centreline::ClosedForm(segs),
                    )
                }
                _ => {
                    return Err(centreline_line(
                        "[centreline] needs `length` with either both `x` and `z` (closed form) or `tangent`, \
                     or a list of [[centreline.segment]] (each with length, x, z) and no `length`",
                    ))
                }
            };

        // Presets: every preset named anywhere gets a full value vector, starting from defaults.
        let mut names: Vec<&String> = common.presets.keys().chain(raw.presets.keys()).collect();
        names.sort();
        names.dedup();
        let mut presets = Vec::new();
        for pname in names {
            let mut values: Vec<f64> = parameters.iter().map(|p| p.default).collect();
            let mut description = String::new();
            for (path, src, table) in [(common_path, common_src, &common.presets), (gait_path, gait_src, &raw.presets)]
            {
                let Some(preset) = table.get(pname) else {
                    continue;
                };
                if description.is_empty() {
                    description = preset.description.clone();
                }
                for (key, value) in preset.values.get_ref() {
                    let Some(i) = parameters.iter().position(|p| &p.name == key) else {
                        return Err(err_at(
                            path,
                            src,
                            preset.values.span(),
                            format!("preset `{pname}` sets unknown parameter `{key}`"),
                        ));
                    };
                    let x = value.to_si().map_err(|m| {
                        err_at(path, src, preset.values.span(), format!("preset `{pname}`, `{key}`: {m}"))
                    })?;
                    let p = &parameters[i];
                    if !(p.min..=p.max).contains(&x) {
                        return Err(err_at(
                            path,
                            src,
                            preset.values.span(),
                            format!("preset `{pname}` sets `{key}` = {x}, outside its range [{}, {}]", p.min, p.max),
                        ));
                    }
                    values[i] = x;
                }
            }
            presets.push(Preset { name: pname.clone(), description, values });
        }

        Ok(Gait {
            path: gait_path.to_path_buf(),
            name,
            description: raw.description.clone(),
            parameters,
            time,
            length,
            centreline,
            presets,
            quadrature: {
                let q = raw.quadrature;
                if !(1..=512).contains(&q.time) || !(1..=256).contains(&q.arc) {
                    return Err(CodegenError::Gait {
                        file: gait_path.to_path_buf(),
                        line: None,
                        message: format!(
                            "[quadrature] sizes must be time in 1..=512 and arc in 1..=256, got {} and {}",
                            q.time, q.arc
                        ),
                    });
                }
                q
            },
        })
    }
}

fn read(path: &Path) -> Result<String, CodegenError> {
    std::fs::read_to_string(path).map_err(|e| CodegenError::Io { file: path.to_path_buf(), message: e.to_string() })
}

fn toml_error(path: &Path, src: &str, e: toml::de::Error) -> CodegenError {
    CodegenError::Gait {
        file: path.to_path_buf(),
        line: e.span().map(|s| line_of(src, s.start)),
        message: e.message().to_string(),
    }
}

fn located(path: &Path, src: &str, s: &Spanned<String>) -> Located<String> {
    Located { value: s.get_ref().clone(), file: path.to_path_buf(), line: line_of(src, s.span().start) }
}

/// Whether `s` is an ASCII identifier (letter or `_` first, then alphanumerics or `_`).
pub fn is_identifier(s: &str) -> bool {
    let mut chars = s.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_alphabetic())
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
        && !s.ends_with('_')
}

fn validate_parameter(
    path: &Path,
    src: &str,
    p: &RawParameter,
    earlier: &[Parameter],
) -> Result<Parameter, CodegenError> {
    let at = |span: std::ops::Range<usize>, msg: String| CodegenError::Gait {
        file: path.to_path_buf(),
        line: Some(line_of(src, span.start)),
        message: msg,
    };
    let name = p.name.get_ref().clone();
    if !is_identifier(&name) || RESERVED.contains(&name.as_str()) || name.starts_with(RESERVED_PREFIX) {
        return Err(at(
            p.name.span(),
            format!(
                "parameter name `{name}` is reserved or not an identifier (letters, digits, `_`; not ending in `_`; \
                 not starting with `{RESERVED_PREFIX}`)"
            ),
        ));
    }
    if earlier.iter().any(|q| q.name == name) {
        return Err(at(p.name.span(), format!("parameter `{name}` is declared twice")));
    }
    let unit = p.unit.as_ref().ok_or_else(|| {
        at(p.name.span(), format!("parameter `{name}` has no `unit` (write unit = \"1\" for a dimensionless one)"))
    })?;
    let default =
        p.default.as_ref().ok_or_else(|| at(p.name.span(), format!("parameter `{name}` has no `default`")))?;
    let range =
        p.range.as_ref().ok_or_else(|| at(p.name.span(), format!("parameter `{name}` has no `range = [min, max]`")))?;
    let rv = range.get_ref();
    if rv.len() != 2 {
        return Err(at(range.span(), format!("parameter `{name}`: `range` must have two entries [min, max]")));
    }
    let min = rv[0].to_si().map_err(|m| at(range.span(), format!("parameter `{name}`, range: {m}")))?;
    let max = rv[1].to_si().map_err(|m| at(range.span(), format!("parameter `{name}`, range: {m}")))?;
    if min > max {
        return Err(at(range.span(), format!("parameter `{name}`: range [{min}, {max}] is empty")));
    }
    let d = default.get_ref().to_si().map_err(|m| at(default.span(), format!("parameter `{name}`, default: {m}")))?;
    if !(min..=max).contains(&d) {
        return Err(at(default.span(), format!("parameter `{name}`: default {d} is outside its range [{min}, {max}]")));
    }
    Ok(Parameter { name, unit: unit.get_ref().clone(), default: d, min, max, description: p.description.clone() })
}
