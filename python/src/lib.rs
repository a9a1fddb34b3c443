//! The Python binding of fishturn: thin wrappers that call the same library
//! functions the CLI calls, with numpy arrays in and out. The Python-facing
//! signatures, docstrings and conversions of strings are in
//! `python/fishturn/__init__.py`; everything here raises `ValueError` (never
//! panics) on bad input, with the library's message.

use fishturn::gait;
use fishturn::sweep::{Observer, Row, Vary};
use fishturn::{BodyModel, Model};
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

fn err(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A JSON value as the equivalent plain Python object (exact floats).
fn to_py(py: Python<'_>, v: &serde_json::Value) -> PyResult<Py<PyAny>> {
    Ok(match v {
        serde_json::Value::Null => py.None(),
        serde_json::Value::Bool(b) => b.into_pyobject(py)?.to_owned().into_any().unbind(),
        serde_json::Value::Number(n) => match (n.as_i64(), n.as_f64()) {
            (Some(i), _) if !n.is_f64() => i.into_pyobject(py)?.into_any().unbind(),
            (_, Some(f)) => f.into_pyobject(py)?.into_any().unbind(),
            _ => py.None(),
        },
        serde_json::Value::String(s) => s.into_pyobject(py)?.into_any().unbind(),
        serde_json::Value::Array(a) => {
            let l = PyList::empty(py);
            for x in a {
                l.append(to_py(py, x)?)?;
            }
            l.into_any().unbind()
        }
        serde_json::Value::Object(m) => {
            let d = PyDict::new(py);
            for (k, x) in m {
                d.set_item(k, to_py(py, x)?)?;
            }
            d.into_any().unbind()
        }
    })
}

fn serialise(py: Python<'_>, x: &impl serde::Serialize) -> PyResult<Py<PyAny>> {
    to_py(py, &serde_json::to_value(x).map_err(err)?)
}

/// The model and its parameter vector from `gait`, `preset`, `body` (`"paper"` or
/// `"planar"`), `body_preset` and the parameter settings (SI floats, or strings with
/// an optional `deg`/`rad` suffix, as `--set` takes them; with the planar body also
/// its parameters and `spheroid="LxD"`).
fn point(
    gait: &str,
    preset: &str,
    body: &str,
    body_preset: Option<&str>,
    params: Option<&Bound<'_, PyDict>>,
) -> PyResult<(Model, Vec<f64>)> {
    let g = gait::find(gait).map_err(err)?;
    let kind = BodyModel::parse(body).map_err(err)?;
    if body_preset.is_some() && kind != BodyModel::Planar {
        return Err(err("body_preset: the paper's body has no body preset; pass body=\"planar\""));
    }
    let model = Model::new(g, kind);
    g.preset(preset).map_err(err)?;
    let mut values = model.point(preset, body_preset).map_err(err)?;
    if let Some(p) = params {
        for (k, v) in p.iter() {
            let key: String = k.extract()?;
            set(&model, &mut values, &key, &v)?;
        }
    }
    model.check_shape(&values).map_err(|e| err(format!("gait {gait} at these parameters: {e}")))?;
    Ok((model, values))
}

fn set(g: &Model, values: &mut [f64], key: &str, v: &Bound<'_, PyAny>) -> PyResult<()> {
    if let Ok(s) = v.extract::<String>() {
        return g.set(values, &format!("{key}={s}")).map_err(err);
    }
    let x: f64 = v.extract().map_err(|_| err(format!("`{key}`: expected a number or a string such as \"20deg\"")))?;
    let i = g.require(key).map_err(err)?;
    g.check(i, x).map_err(err)?;
    values[i] = x;
    Ok(())
}

/// `uncertainty=`: a calibration's JSON text and where it came from, bound to the
/// model and preset, its estimates put into `values`. A fitted parameter may not
/// also be given in `params` nor varied or designed (`others`).
fn calibration(
    model: &Model,
    values: &mut [f64],
    preset: &str,
    body_preset: Option<&str>,
    params: Option<&Bound<'_, PyDict>>,
    uncertainty: Option<(String, String)>,
    others: &[(&str, Vec<usize>)],
) -> PyResult<Option<fishturn::uncertainty::Bound>> {
    let Some((text, source)) = uncertainty else { return Ok(None) };
    let cal =
        fishturn::uncertainty::Calibration::from_json(&text, &source).map_err(|e| err(format!("uncertainty: {e}")))?;
    let bound = cal.bind(model, preset, body_preset).map_err(|e| err(format!("uncertainty: {e}")))?;
    if let Some(p) = params {
        for (k, _) in p.iter() {
            let key: String = k.extract()?;
            if model.index(&key).is_some_and(|i| bound.fits(i)) {
                return Err(err(format!(
                    "{key}: `{key}` is estimated in {source}; its value and uncertainty come from the fit"
                )));
            }
        }
    }
    for (what, indices) in others {
        if let Some(&i) = indices.iter().find(|&&i| bound.fits(i)) {
            return Err(err(format!(
                "{what}: `{}` is estimated in {source}; a fitted parameter cannot also be {what}",
                model.parameters[i].name,
                what = if *what == "vary" { "varied" } else { "designed" }
            )));
        }
    }
    bound.apply(values);
    Ok(Some(bound))
}

/// Gaits with parameters, units, defaults, ranges and presets.
/// The flexible fin's periodic response (`fishturn fin`): the summary as a dict,
/// with numpy arrays over the beat, or with `vary = (key, values)` one per value,
/// continued from the previous (a list).
#[pyfunction]
#[pyo3(signature = (preset, params=None, modes=None, arc_nodes=None, time_nodes=None, vary=None))]
fn fin<'py>(
    py: Python<'py>,
    preset: &str,
    params: Option<&Bound<'py, PyDict>>,
    modes: Option<usize>,
    arc_nodes: Option<usize>,
    time_nodes: Option<usize>,
    vary: Option<(String, Vec<f64>)>,
) -> PyResult<Py<PyAny>> {
    use fishturn::fin::{
        natural_frequencies, periodic_response_from, response_curve, FinAccuracy, FinParams, Tolerance,
    };
    let mut p = FinParams::preset(preset).map_err(err)?;
    if let Some(d) = params {
        for (k, v) in d.iter() {
            let key: String = k.extract()?;
            let text = match v.extract::<String>() {
                Ok(s) => s,
                Err(_) => {
                    let x: f64 = v
                        .extract()
                        .map_err(|_| err(format!("`{key}`: expected a number or a string such as \"20deg\"")))?;
                    format!("{x:e}")
                }
            };
            p.set(&format!("{key}={text}")).map_err(err)?;
        }
    }
    let d = FinAccuracy::default();
    let acc = FinAccuracy {
        modes: modes.unwrap_or(d.modes),
        arc_nodes: arc_nodes.unwrap_or(d.arc_nodes),
        time_nodes: time_nodes.unwrap_or(d.time_nodes),
    };
    acc.check().map_err(err)?;
    let one = |py: Python<'py>, r: &fishturn::fin::FinResponse| -> PyResult<Py<PyAny>> {
        let natural = natural_frequencies(&r.params, &acc, 2).map_err(err)?;
        let out = serialise(py, &r.summary(&natural))?;
        let dict = out.bind(py).cast::<PyDict>()?.clone();
        dict.set_item("time", PyArray1::from_vec(py, r.time.clone()))?;
        dict.set_item("mean_curvature", PyArray1::from_vec(py, r.mean_curvature()))?;
        dict.set_item("shaft_torque_t", PyArray1::from_vec(py, r.torque.clone()))?;
        dict.set_item("tip_x", PyArray1::from_vec(py, r.tip.iter().map(|t| t[0]).collect()))?;
        dict.set_item("tip_z", PyArray1::from_vec(py, r.tip.iter().map(|t| t[1]).collect()))?;
        let n = r.n_modes();
        let modes =
            numpy::PyArray2::from_vec2(py, &r.modes.chunks(n).map(<[f64]>::to_vec).collect::<Vec<_>>()).map_err(err)?;
        dict.set_item("modes", modes)?;
        Ok(out)
    };
    match vary {
        None => {
            let r = py.detach(|| periodic_response_from(&p, &acc, None, Tolerance::default())).map_err(err)?;
            one(py, &r)
        }
        Some((key, values)) => {
            let index = FinParams::index(&key).map_err(err)?;
            let curve = py.detach(|| response_curve(&p, &acc, index, &values)).map_err(err)?;
            let out = PyList::empty(py);
            for r in &curve {
                out.append(one(py, r)?)?;
            }
            Ok(out.into_any().unbind())
        }
    }
}

#[pyfunction]
fn gaits(py: Python<'_>) -> PyResult<Py<PyAny>> {
    let out = PyList::empty(py);
    for g in gait::gaits() {
        let d = PyDict::new(py);
        d.set_item("name", g.name)?;
        d.set_item("description", g.description)?;
        let params = PyList::empty(py);
        for p in g.parameters {
            let pd = PyDict::new(py);
            pd.set_item("name", p.name)?;
            pd.set_item("unit", p.unit)?;
            pd.set_item("default", p.default)?;
            pd.set_item("min", p.min)?;
            pd.set_item("max", p.max)?;
            pd.set_item("description", p.description)?;
            params.append(pd)?;
        }
        d.set_item("parameters", params)?;
        let presets = PyDict::new(py);
        for pr in g.presets {
            let pd = PyDict::new(py);
            pd.set_item("description", pr.description)?;
            let vals = PyDict::new(py);
            for (p, x) in g.parameters.iter().zip(pr.values) {
                vals.set_item(p.name, *x)?;
            }
            pd.set_item("values", vals)?;
            presets.set_item(pr.name, pd)?;
        }
        d.set_item("presets", presets)?;
        out.append(d)?;
    }
    Ok(out.into_any().unbind())
}

/// The planar body's parameters: names, units, defaults, ranges.
#[pyfunction]
fn body_parameters(py: Python<'_>) -> PyResult<Py<PyAny>> {
    let out = PyList::empty(py);
    for p in fishturn::body::PARAMETERS.iter() {
        let pd = PyDict::new(py);
        pd.set_item("name", p.name)?;
        pd.set_item("unit", p.unit)?;
        pd.set_item("default", p.default)?;
        pd.set_item("min", p.min)?;
        pd.set_item("max", p.max)?;
        pd.set_item("description", p.description)?;
        out.append(pd)?;
    }
    Ok(out.into_any().unbind())
}

/// The planar body's parameters and presets, each preset value with its source.
#[pyfunction]
fn bodies(py: Python<'_>) -> PyResult<Py<PyAny>> {
    let out = PyList::empty(py);
    for pr in fishturn::body::presets() {
        let d = PyDict::new(py);
        d.set_item("name", pr.name)?;
        d.set_item("description", &pr.description)?;
        let vals = PyDict::new(py);
        let sources = PyDict::new(py);
        for ((p, x), src) in fishturn::body::PARAMETERS.iter().zip(pr.body.values()).zip(&pr.sources) {
            vals.set_item(p.name, x)?;
            sources.set_item(p.name, src)?;
        }
        d.set_item("values", vals)?;
        d.set_item("sources", sources)?;
        d.set_item("shape", &pr.shape)?;
        out.append(d)?;
    }
    Ok(out.into_any().unbind())
}

/// A float64 numpy array.
type Array<'py> = Bound<'py, PyArray1<f64>>;

/// `(a, A)`: the balance coefficients a0..a5 and A0..A5.
#[pyfunction]
#[pyo3(signature = (gait, preset, params=None))]
fn coefficients<'py>(
    py: Python<'py>,
    gait: &str,
    preset: &str,
    params: Option<&Bound<'py, PyDict>>,
) -> PyResult<(Array<'py>, Array<'py>)> {
    let (m, values) = point(gait, preset, "paper", None, params)?;
    let c = fishturn::coefficients::coefficients(m.gait, &values);
    Ok((PyArray1::from_slice(py, &c.a), PyArray1::from_slice(py, &c.big_a)))
}

/// Every steady turn: the report of `roots --json` (with `uncertainty`, that of
/// `roots --uncertainty --json`).
#[pyfunction]
#[pyo3(signature = (gait, preset, body, body_preset, params=None, uncertainty=None, probability=Vec::new(), periodic=None))]
#[allow(clippy::too_many_arguments)]
fn steady_turns(
    py: Python<'_>,
    gait: &str,
    preset: &str,
    body: &str,
    body_preset: Option<&str>,
    params: Option<&Bound<'_, PyDict>>,
    uncertainty: Option<(String, String)>,
    probability: Vec<String>,
    periodic: Option<PeriodicSpec>,
) -> PyResult<Py<PyAny>> {
    if periodic.is_some() && uncertainty.is_some() {
        return Err(err("periodic=True: not with uncertainty= (the delta method's bands are the averaged roots')"));
    }
    if !probability.is_empty() && uncertainty.is_none() {
        return Err(err("probability: needs uncertainty= (a calibration)"));
    }
    let events = probability
        .iter()
        .map(|e| fishturn::uncertainty::Event::parse(e).map_err(|m| err(format!("probability: {m}"))))
        .collect::<PyResult<Vec<_>>>()?;
    let (m, mut values) = point(gait, preset, body, body_preset, params)?;
    let source = uncertainty.as_ref().map(|u| u.1.clone()).unwrap_or_default();
    let setup = periodic_setup(&m, &values, periodic)?;
    let bound = calibration(&m, &mut values, preset, body_preset, params, uncertainty, &[])?;
    let report = m.turns(&values).map_err(err)?;
    if let Some(setup) = setup {
        let exact = fishturn::periodic::Exact::new(&m, &values, &setup).map_err(err)?;
        let outcomes = py.detach(|| exact.turns(&report, &setup.options));
        let body = m.body_of(&values).map(|b| fishturn::simulate::Body { mass: b.mass, inertia: b.inertia });
        return to_py(
            py,
            &fishturn::periodic::annotate(&report, &outcomes, fishturn::periodic::setup_json(&setup, body)),
        );
    }
    match bound {
        None => serialise(py, &report),
        Some(b) => {
            let bands = fishturn::uncertainty::report_uncertainty(&m, &values, &b, &report);
            to_py(py, &fishturn::uncertainty::annotate(&report, &bands, &b, &source, &events))
        }
    }
}

/// The sweep's rows as columns.
#[derive(Default)]
struct Columns<'a> {
    /// With `uncertainty`: each row's band.
    bands: Option<fishturn::uncertainty::RowBands<'a>>,
    /// `se_R, R_lo, R_hi, se_T1, T1_lo, T1_hi, se_u, se_beta, beta_lo, beta_hi`.
    band_columns: [Vec<f64>; 10],
    x: Vec<f64>,
    y: Vec<f64>,
    branch: Vec<i64>,
    omega1: Vec<f64>,
    v: Vec<f64>,
    radius: Vec<f64>,
    period: Vec<f64>,
    physical: Vec<bool>,
    direction: Vec<&'static str>,
    stability: Vec<&'static str>,
    residual: Vec<f64>,
    certified: Vec<bool>,
    beat_ratio: Vec<f64>,
    valid: Vec<bool>,
    event: Vec<&'static str>,
    u: Vec<f64>,
    beta: Vec<f64>,
    speed: Vec<f64>,
    /// With `periodic`: `periodic_omega1, _v, _R, _T1, _multiplier, _pp_omega1, _u, _beta`.
    periodic: [Vec<f64>; 8],
    periodic_stability: Vec<&'static str>,
    periodic_reason: Vec<String>,
    interrupted: Option<PyErr>,
}

impl fishturn::periodic_sweep::PeriodicObserver for Columns<'_> {
    fn row(&mut self, r: &Row, o: &fishturn::periodic::Outcome) -> std::io::Result<()> {
        Observer::row(self, r)?;
        let nan = f64::NAN;
        match o {
            Ok(p) => {
                let mu = p.multipliers.first().map_or(nan, |m| m[0].hypot(m[1]));
                let xs = [
                    p.omega1,
                    p.v,
                    p.radius.unwrap_or(nan),
                    p.period.unwrap_or(nan),
                    mu,
                    p.pp_omega1,
                    p.u.unwrap_or(nan),
                    p.beta.unwrap_or(nan),
                ];
                for (c, x) in self.periodic.iter_mut().zip(xs) {
                    c.push(x);
                }
                self.periodic_stability.push(p.stability.as_str());
                self.periodic_reason.push(String::new());
            }
            Err(f) => {
                for c in self.periodic.iter_mut() {
                    c.push(nan);
                }
                self.periodic_stability.push("");
                self.periodic_reason.push(f.to_string());
            }
        }
        Ok(())
    }

    fn progress(&mut self, done: u64) -> std::io::Result<()> {
        Observer::progress(self, done)
    }
}

impl Observer for Columns<'_> {
    fn row(&mut self, r: &Row) -> std::io::Result<()> {
        if let Some(b) = &mut self.bands {
            let u = b.of(r);
            let band = |x: Option<fishturn::uncertainty::Band>| x.map_or([f64::NAN; 3], |b| [b.se, b.lo, b.hi]);
            let [r0, r1, r2] = band(u.as_ref().and_then(|u| u.radius));
            let [t0, t1, t2] = band(u.as_ref().and_then(|u| u.period));
            let se_u = u.as_ref().and_then(|u| u.u).map_or(f64::NAN, |b| b.se);
            let [b0, b1, b2] = band(u.as_ref().and_then(|u| u.beta));
            for (col, x) in self.band_columns.iter_mut().zip([r0, r1, r2, t0, t1, t2, se_u, b0, b1, b2]) {
                col.push(x);
            }
        }
        let t = &r.turn;
        self.x.push(r.x);
        self.y.push(r.y.unwrap_or(f64::NAN));
        self.branch.push(r.branch as i64);
        self.omega1.push(t.omega1);
        self.v.push(t.v);
        self.radius.push(t.radius.unwrap_or(f64::NAN));
        self.period.push(t.period.unwrap_or(f64::NAN));
        self.physical.push(t.physical);
        self.direction.push(t.direction.as_str());
        self.stability.push(t.stability.as_str());
        self.residual.push(t.residual);
        self.certified.push(r.certified);
        self.beat_ratio.push(t.beat_ratio.unwrap_or(f64::NAN));
        self.valid.push(t.valid.unwrap_or(true));
        self.event.push(r.event.unwrap_or(""));
        if let Some(p) = t.planar {
            self.u.push(p.u);
            self.beta.push(p.beta);
            self.speed.push(p.speed);
        }
        Ok(())
    }

    fn progress(&mut self, _done: u64) -> std::io::Result<()> {
        // between chunks: let Python deliver a pending Ctrl-C
        if let Err(e) = Python::attach(|py| py.check_signals()) {
            self.interrupted = Some(e);
            return Err(std::io::Error::new(std::io::ErrorKind::Interrupted, "interrupted"));
        }
        Ok(())
    }
}

/// A sweep over one or two parameters' values (any arrays): the CSV's columns.
#[pyfunction]
#[pyo3(signature = (gait, preset, vary, body, body_preset, params=None, uncertainty=None, periodic=None))]
#[allow(clippy::too_many_arguments)]
fn sweep<'py>(
    py: Python<'py>,
    gait: &str,
    preset: &str,
    vary: &Bound<'py, PyDict>,
    body: &str,
    body_preset: Option<&str>,
    params: Option<&Bound<'py, PyDict>>,
    uncertainty: Option<(String, String)>,
    periodic: Option<PeriodicSpec>,
) -> PyResult<Bound<'py, PyDict>> {
    if periodic.is_some() && uncertainty.is_some() {
        return Err(err("periodic=True: not with uncertainty= (the delta method's bands are the averaged roots')"));
    }
    let (model, mut base) = point(gait, preset, body, body_preset, params)?;
    let g = &model;
    if vary.is_empty() || vary.len() > 2 {
        return Err(err(format!("vary: expected one or two parameters, got {}", vary.len())));
    }
    let mut varies = Vec::new();
    for (k, v) in vary.iter() {
        let key: String = k.extract()?;
        let i = g.require(&key).map_err(err)?;
        if varies.iter().any(|x: &Vary| x.index == i) {
            return Err(err(format!("vary: `{key}` given twice")));
        }
        let arr: PyReadonlyArray1<'_, f64> =
            v.extract().map_err(|_| err(format!("vary[{key:?}]: expected a one-dimensional array of numbers")))?;
        let values = arr.as_slice().map(|s| s.to_vec()).unwrap_or_else(|_| arr.as_array().to_vec());
        if values.is_empty() {
            return Err(err(format!("vary[{key:?}]: no values")));
        }
        for x in &values {
            g.check(i, *x).map_err(err)?;
        }
        varies.push(Vary::list(&key, i, values));
    }
    let swept = varies.iter().map(|v| v.index).collect();
    let setup = periodic_setup(g, &base, periodic)?;
    let bound = calibration(g, &mut base, preset, body_preset, params, uncertainty, &[("vary", swept)])?;
    let mut cols = Columns {
        bands: bound.as_ref().map(|b| fishturn::uncertainty::RowBands::new(g, &base, &varies, b)),
        ..Columns::default()
    };
    let result = py.detach(|| match &setup {
        Some(s) => fishturn::periodic_sweep::run(g, &base, &varies, s, &mut cols),
        None => fishturn::sweep::run(g, &base, &varies, &mut cols),
    });
    if let Some(e) = cols.interrupted.take() {
        return Err(e);
    }
    result.map_err(err)?;
    let d = PyDict::new(py);
    d.set_item(&varies[0].key, PyArray1::from_vec(py, std::mem::take(&mut cols.x)))?;
    if let Some(v2) = varies.get(1) {
        d.set_item(&v2.key, PyArray1::from_vec(py, std::mem::take(&mut cols.y)))?;
    }
    d.set_item("branch", PyArray1::from_vec(py, cols.branch))?;
    d.set_item("omega1", PyArray1::from_vec(py, cols.omega1))?;
    d.set_item("v", PyArray1::from_vec(py, cols.v))?;
    d.set_item("R", PyArray1::from_vec(py, cols.radius))?;
    d.set_item("T1", PyArray1::from_vec(py, cols.period))?;
    d.set_item("physical", PyArray1::from_vec(py, cols.physical))?;
    d.set_item("direction", cols.direction)?;
    d.set_item("stability", cols.stability)?;
    d.set_item("residual", PyArray1::from_vec(py, cols.residual))?;
    d.set_item("certified", PyArray1::from_vec(py, cols.certified))?;
    d.set_item("beat_ratio", PyArray1::from_vec(py, cols.beat_ratio))?;
    d.set_item("valid", PyArray1::from_vec(py, cols.valid))?;
    d.set_item("event", cols.event)?;
    if model.is_planar() {
        d.set_item("u", PyArray1::from_vec(py, cols.u))?;
        d.set_item("beta", PyArray1::from_vec(py, cols.beta))?;
        d.set_item("speed", PyArray1::from_vec(py, cols.speed))?;
    }
    if setup.is_some() {
        let names = [
            "periodic_omega1",
            "periodic_v",
            "periodic_R",
            "periodic_T1",
            "periodic_multiplier",
            "periodic_pp_omega1",
            "periodic_u",
            "periodic_beta",
        ];
        let n = if model.is_planar() { 8 } else { 6 };
        for (name, col) in names.iter().zip(std::mem::take(&mut cols.periodic)).take(n) {
            d.set_item(name, PyArray1::from_vec(py, col))?;
        }
        d.set_item("periodic_stability", std::mem::take(&mut cols.periodic_stability))?;
        d.set_item("periodic_reason", std::mem::take(&mut cols.periodic_reason))?;
    }
    if cols.bands.is_some() {
        let names = ["se_R", "R_lo", "R_hi", "se_T1", "T1_lo", "T1_hi", "se_u", "se_beta", "beta_lo", "beta_hi"];
        let n = if model.is_planar() { 10 } else { 6 };
        for (name, col) in names.iter().zip(cols.band_columns).take(n) {
            d.set_item(name, PyArray1::from_vec(py, col))?;
        }
    }
    Ok(d)
}

/// The body's mass and inertia: `mass`, `inertia`, or the planar body's own
/// (`simulate` and `follow`).
fn plant_body(
    planar: Option<fishturn::body::Body>,
    mass: Option<f64>,
    inertia: Option<f64>,
    sideslip: bool,
) -> PyResult<(f64, f64)> {
    let (mass, inertia) = match (planar, mass, inertia) {
        (Some(_), Some(_), _) | (Some(_), _, Some(_)) => {
            return Err(err("mass/inertia: with body=\"planar\" the body's own M and J are used (params M, J)"))
        }
        (Some(b), None, None) => (b.mass, b.inertia),
        (None, Some(m), Some(j)) => (m, j),
        _ => return Err(err("mass and inertia are required with the paper's body (or body=\"planar\")")),
    };
    if planar.is_some() && sideslip {
        return Err(err("sideslip: with body=\"planar\" the body's own lateral drag, lift and added masses are used"));
    }
    Ok((mass, inertia))
}

/// `drag="abs"` or `"square"`.
fn parse_drag(drag: &str) -> PyResult<fishturn::simulate::Drag> {
    use fishturn::simulate::Drag;
    match drag {
        "abs" => Ok(Drag::Abs),
        "square" => Ok(Drag::Square),
        other => Err(err(format!("drag: expected \"abs\" or \"square\", got {other:?}"))),
    }
}

/// `periodic=(mass, inertia, drag, accuracy)` of the wrapper: the setup of the
/// periodic turns (the paper's body needs its mass and inertia, the planar body
/// has its own), checked as the CLI checks `--periodic`.
type PeriodicSpec = (Option<f64>, Option<f64>, Option<String>, f64);

fn periodic_setup(
    model: &Model,
    values: &[f64],
    spec: Option<PeriodicSpec>,
) -> PyResult<Option<fishturn::periodic::Setup>> {
    let Some((mass, inertia, drag, accuracy)) = spec else { return Ok(None) };
    let body = match (model.is_planar(), mass, inertia) {
        (true, None, None) => None,
        (true, _, _) => {
            return Err(err("mass/inertia: with body=\"planar\" the body's own M and J are used (params M, J)"))
        }
        (false, Some(mass), Some(inertia)) => Some(fishturn::simulate::Body { mass, inertia }),
        (false, _, _) => {
            return Err(err("periodic=True: the paper's body needs its mass= and inertia= (or body=\"planar\")"))
        }
    };
    let mut setup = fishturn::periodic::Setup::new(body);
    if let Some(d) = drag {
        if model.is_planar() {
            return Err(err("drag: the planar body's drag is v|v|, as in its averages"));
        }
        setup.drag = parse_drag(&d)?;
    }
    setup.options.accuracy = accuracy;
    fishturn::periodic::Exact::new(model, values, &setup).map_err(|e| err(format!("periodic: {e}")))?;
    Ok(Some(setup))
}

/// The time-domain model: the trajectory's columns and the summary.
#[pyfunction]
#[pyo3(signature = (gait, preset, mass, inertia, v0, omega1_0, u0, root, duration, sample, drag, tolerance, sideslip, body, body_preset, params=None, schedule_path=None, schedule_columns=None, anchored_fin=false, fin_steps=None, fin_loads=None))]
#[allow(clippy::too_many_arguments)]
fn simulate<'py>(
    py: Python<'py>,
    gait: &str,
    preset: &str,
    mass: Option<f64>,
    inertia: Option<f64>,
    v0: f64,
    omega1_0: f64,
    u0: f64,
    root: Option<usize>,
    duration: Option<f64>,
    sample: Option<f64>,
    drag: &str,
    tolerance: Option<f64>,
    sideslip: Option<(f64, f64)>,
    body: &str,
    body_preset: Option<&str>,
    params: Option<&Bound<'py, PyDict>>,
    schedule_path: Option<std::path::PathBuf>,
    schedule_columns: Option<Vec<(String, Vec<String>)>>,
    anchored_fin: bool,
    fin_steps: Option<usize>,
    fin_loads: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    use fishturn::simulate::{Body, Options, Sideslip};
    let free_fin = free_fin_steps(gait, anchored_fin, fin_steps, fin_loads)?;
    let (model, all_values) = point(gait, preset, body, body_preset, params)?;
    let g = model.gait;
    let values = model.gait_values(&all_values).to_vec();
    let planar = model.body_of(&all_values);
    let (mass, inertia) = plant_body(planar, mass, inertia, sideslip.is_some())?;
    let f = values[g.require("f").map_err(err)?];
    let drag = parse_drag(drag)?;
    let initial = match root {
        Some(n) => {
            let report = model.turns(&all_values).map_err(err)?;
            let r = report.roots.get(n).ok_or_else(|| {
                err(format!("root={n}: the averaged model has {} steady turn(s) here", report.roots.len()))
            })?;
            ((r.v, r.omega1), r.planar.map_or(u0, |p| p.u))
        }
        None => ((v0, omega1_0), u0),
    };
    let (initial, u0) = initial;
    let opts = Options {
        body: Body { mass, inertia },
        initial,
        duration: duration.unwrap_or(400.0 / f),
        sample: sample.unwrap_or(0.125 / f),
        drag,
        tolerance: tolerance.unwrap_or(fishturn::simulate::DEFAULT_TOLERANCE),
        sideslip: match planar {
            Some(b) => Some(Sideslip::of(&b, u0)),
            None => {
                sideslip.map(|(area, coefficient)| Sideslip { area, coefficient, initial_u: u0, ..Default::default() })
            }
        },
    };
    opts.check(f).map_err(err)?;
    // a gait schedule: a file, or the wrapper's columns of text fields (checked as the CLI checks a file)
    let table = match (schedule_path, schedule_columns) {
        (Some(p), _) => Some(fishturn::data::Table::read(&p).map_err(err)?),
        (None, Some(c)) => Some(fishturn::data::Table::from_columns("schedule", c).map_err(err)?),
        (None, None) => None,
    };
    let changes = match &table {
        Some(t) => t.schedule(g).map_err(|e| err(format!("schedule: {e}")))?,
        None => Vec::new(),
    };
    let segs = fishturn::simulate::segments(g, &values, &changes, opts.duration).map_err(err)?;
    let (sim, fin) = if let Some((steps, loads)) = free_fin {
        let run = py.detach(|| fishturn::fin_swim::simulate_segments(&segs, &opts, steps, loads)).map_err(err)?;
        (run.simulation, Some(run.fin))
    } else {
        (py.detach(|| fishturn::simulate::simulate_segments(g, &segs, &opts)).map_err(err)?, None)
    };
    let d = PyDict::new(py);
    if let Some(f) = &fin {
        d.set_item("curvature", PyArray1::from_vec(py, f.samples.clone()))?;
    }
    let col = |get: fn(&fishturn::simulate::Sample) -> f64| sim.samples.iter().map(get).collect::<Vec<f64>>();
    d.set_item("t", PyArray1::from_vec(py, col(|s| s.t)))?;
    d.set_item("x", PyArray1::from_vec(py, col(|s| s.x)))?;
    d.set_item("z", PyArray1::from_vec(py, col(|s| s.z)))?;
    d.set_item("heading", PyArray1::from_vec(py, col(|s| s.heading)))?;
    d.set_item("v", PyArray1::from_vec(py, col(|s| s.v)))?;
    d.set_item("omega1", PyArray1::from_vec(py, col(|s| s.omega1)))?;
    if sideslip.is_some() || planar.is_some() {
        d.set_item("u", PyArray1::from_vec(py, col(|s| s.u.unwrap_or(0.0))))?;
    }
    for k in fishturn::simulate::scheduled_parameters(&changes) {
        let column: Vec<f64> = sim.samples.iter().map(|s| sim.values_at(s.t)[k]).collect();
        d.set_item(g.parameters[k].name, PyArray1::from_vec(py, column))?;
    }
    // the periodic turn of the nearest averaged root, as `simulate --json`'s summary has it
    let last = &segs.last().expect("at least one stretch").values;
    let periodic = py.detach(|| fishturn::periodic::of_simulation(g, last, &opts, &sim.summary));
    let mut summary = serde_json::to_value(&sim.summary).map_err(err)?;
    if let Some(obj) = summary.as_object_mut() {
        match &periodic {
            Some(o) => fishturn::periodic::insert(obj, o),
            None => {
                obj.insert("periodic".into(), serde_json::Value::Null);
                obj.insert("periodic_reason".into(), "no averaged root".into());
            }
        }
        if gait == fishturn::fin_gait::SPEC.name {
            // as `simulate --json`'s summary has it
            let mut f = match &fin {
                Some(f) => serde_json::to_value(f).map_err(err)?,
                None => serde_json::json!({}),
            };
            if let Some(o) = f.as_object_mut() {
                o.insert("free".into(), fin.is_some().into());
            }
            obj.insert("fin".into(), f);
        }
    }
    d.set_item("summary", to_py(py, &summary)?)?;
    if !changes.is_empty() {
        d.set_item("segments", serialise(py, &sim.segments)?)?;
    }
    Ok(d)
}

/// `anchored_fin`, `fin_steps` and `fin_loads` of `simulate` and `follow`: with
/// the gait `fin` and without `anchored_fin`, the free fin's Radau IIA steps per
/// beat and its loads; the arguments checked together as the command line's flags
/// (`fishturn::fin_swim::free_fin_options`).
fn free_fin_steps(
    gait: &str,
    anchored_fin: bool,
    fin_steps: Option<usize>,
    fin_loads: Option<&str>,
) -> PyResult<Option<(usize, fishturn::fin_swim::FinLoads)>> {
    use fishturn::fin_swim::{free_fin_options, FinLoads, FinOption, FinOptionError, STEPS_PER_BEAT};
    let name = |o: FinOption| match o {
        FinOption::Anchored => "anchored_fin",
        FinOption::Steps => "fin_steps",
        FinOption::Loads => "fin_loads",
    };
    let (steps, loads) = match free_fin_options(gait, anchored_fin, fin_steps, fin_loads) {
        Ok(None) => return Ok(None),
        Ok(Some(free)) => free,
        Err(FinOptionError::NotTheFin(o)) => {
            return Err(err(format!("{}: only with gait='fin' (this run's gait is {gait})", name(o))))
        }
        Err(FinOptionError::Anchored(o)) => {
            return Err(err(format!(
                "{}: the anchored fin has no dynamics of its own to integrate (drop anchored_fin)",
                name(o)
            )))
        }
        Err(FinOptionError::Steps(n)) => {
            return Err(err(format!(
                "fin_steps={n}: expected {} to {} steps per beat",
                STEPS_PER_BEAT.0, STEPS_PER_BEAT.1
            )))
        }
    };
    let loads = match loads {
        None => FinLoads::Strip,
        Some(text) => FinLoads::parse(text).ok_or_else(|| {
            let names: Vec<&str> = FinLoads::ALL.iter().map(|(n, _)| *n).collect();
            err(format!("fin_loads={text:?}: expected one of {}", names.join(", ")))
        })?,
    };
    Ok(Some((steps, loads)))
}

/// A closed-loop run (`fishturn follow`): trajectory columns, beats, summary, controller.
#[pyfunction]
#[pyo3(signature = (gait, preset, mass, inertia, task, actuate, limits, feedforward, gains, map_params, lookahead, acceptance, band, initial, duration, sample, drag, tolerance, sideslip, body, body_preset, params=None, speed=None, frequency_limits=None, map_model=None, anchored_fin=false, fin_steps=None, fin_loads=None))]
#[allow(clippy::too_many_arguments)]
fn follow<'py>(
    py: Python<'py>,
    gait: &str,
    preset: &str,
    mass: Option<f64>,
    inertia: Option<f64>,
    task: (String, Vec<f64>),
    actuate: &str,
    limits: Option<(f64, f64)>,
    feedforward: bool,
    gains: Option<(Option<f64>, Option<f64>, Option<f64>)>,
    map_params: Option<&Bound<'py, PyDict>>,
    lookahead: Option<f64>,
    acceptance: Option<f64>,
    band: f64,
    initial: (Option<f64>, f64, f64),
    duration: Option<f64>,
    sample: Option<f64>,
    drag: &str,
    tolerance: Option<f64>,
    sideslip: Option<(f64, f64)>,
    body: &str,
    body_preset: Option<&str>,
    params: Option<&Bound<'py, PyDict>>,
    speed: Option<f64>,
    frequency_limits: Option<(f64, f64)>,
    map_model: Option<&str>,
    anchored_fin: bool,
    fin_steps: Option<usize>,
    fin_loads: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    use fishturn::follow::{self as fl, FollowOptions, Gains, SpeedHold, Task};
    use fishturn::simulate::{Body, Options, Sideslip};
    let free_fin = free_fin_steps(gait, anchored_fin, fin_steps, fin_loads)?;
    let (model, all_values) = point(gait, preset, body, body_preset, params)?;
    let g = model.gait;
    let values = model.gait_values(&all_values).to_vec();
    let planar = model.body_of(&all_values);
    let (mass, inertia) = plant_body(planar, mass, inertia, sideslip.is_some())?;
    let drag = parse_drag(drag)?;
    let index = g.require(actuate).map_err(|e| err(format!("actuate: {e}")))?;
    let spec = &g.parameters[index];
    let task = match (task.0.as_str(), task.1.as_slice()) {
        ("heading", [h]) => Task::Heading(*h),
        ("turn_rate", [w]) => Task::TurnRate(*w),
        ("circle", [r]) => Task::Circle { radius: *r, centre: None },
        ("circle", [r, x, z]) => Task::Circle { radius: *r, centre: Some((*x, *z)) },
        ("waypoints", xz) if xz.len() % 2 == 0 => Task::Waypoints(xz.chunks(2).map(|c| (c[0], c[1])).collect()),
        (name, _) => return Err(err(format!("task: unknown task {name:?}"))),
    };
    let map_values = match map_params {
        None => None,
        Some(d) => {
            let mut mv = values.clone();
            let m = Model::paper(g);
            for (k, v) in d.iter() {
                let key: String = k.extract()?;
                set(&m, &mut mv, &key, &v).map_err(|e| err(format!("map_params: {e}")))?;
            }
            Some(mv)
        }
    };
    let fi = g.require("f").map_err(err)?;
    let f = values[fi];
    let fspec = &g.parameters[fi];
    let speed = speed.map(|target| SpeedHold {
        target,
        limits: frequency_limits.unwrap_or(((0.5 * f).max(fspec.min), (2.0 * f).min(fspec.max))),
    });
    let map_body = match map_model {
        None | Some("paper") => None,
        Some("planar") => Some(planar.ok_or_else(|| err("map=\"planar\": needs body=\"planar\""))?),
        Some(other) => return Err(err(format!("map: expected \"paper\" or \"planar\", got {other:?}"))),
    };
    let mut opts = FollowOptions {
        task,
        actuate: index,
        limits: limits.unwrap_or((spec.min, spec.max)),
        feedforward,
        gains: None,
        map_values,
        lookahead,
        acceptance,
        band: band.to_radians(),
        speed,
        map_body,
    };
    let mut plant = Options {
        body: Body { mass, inertia },
        initial: (0.0, 0.0),
        duration: 200.0 / f,
        sample: sample.unwrap_or(0.125 / f),
        drag,
        tolerance: tolerance.unwrap_or(fishturn::simulate::DEFAULT_TOLERANCE),
        sideslip: None,
    };
    let d = fl::design(g, &values, &plant, &opts).map_err(err)?;
    if let Some((kp, ki, kd)) = gains {
        opts.gains =
            Some(Gains { kp: kp.unwrap_or(d.gains.kp), ki: ki.unwrap_or(d.gains.ki), kd: kd.unwrap_or(d.gains.kd) });
    }
    let (v0, w0, u0) = initial;
    plant.initial = (v0.unwrap_or(d.speed), w0);
    plant.sideslip = match planar {
        Some(b) => Some(Sideslip::of(&b, u0)),
        None => sideslip.map(|(area, coefficient)| Sideslip { area, coefficient, initial_u: u0, ..Default::default() }),
    };
    plant.duration = duration.unwrap_or_else(|| fl::default_duration(&opts.task, &d, 1.0 / f));
    let run = py
        .detach(|| match free_fin {
            None => fl::follow(g, &values, &plant, &opts),
            Some((steps, loads)) => fl::follow_free_fin(&values, &plant, &opts, steps, loads),
        })
        .map_err(err)?;
    let out = PyDict::new(py);
    let col = |get: fn(&fl::Sample) -> f64| run.samples.iter().map(get).collect::<Vec<f64>>();
    out.set_item("t", PyArray1::from_vec(py, col(|s| s.t)))?;
    out.set_item("x", PyArray1::from_vec(py, col(|s| s.x)))?;
    out.set_item("z", PyArray1::from_vec(py, col(|s| s.z)))?;
    out.set_item("heading", PyArray1::from_vec(py, col(|s| s.heading)))?;
    out.set_item("v", PyArray1::from_vec(py, col(|s| s.v)))?;
    out.set_item("omega1", PyArray1::from_vec(py, col(|s| s.omega1)))?;
    if plant.sideslip.is_some() {
        out.set_item("u", PyArray1::from_vec(py, col(|s| s.u.unwrap_or(0.0))))?;
    }
    out.set_item(spec.name, PyArray1::from_vec(py, col(|s| s.command)))?;
    if opts.speed.is_some() {
        out.set_item("f", PyArray1::from_vec(py, col(|s| s.frequency.unwrap_or(f64::NAN))))?;
    }
    out.set_item("reference", PyArray1::from_vec(py, col(|s| s.reference)))?;
    if run.samples.first().is_some_and(|s| s.cross_track.is_some()) {
        out.set_item("cross_track", PyArray1::from_vec(py, col(|s| s.cross_track.unwrap_or(f64::NAN))))?;
    }
    let beats = PyDict::new(py);
    let bcol = |get: fn(&fl::Beat) -> f64| run.beats.iter().map(get).collect::<Vec<f64>>();
    beats.set_item("t", PyArray1::from_vec(py, bcol(|b| b.t)))?;
    beats.set_item("heading", PyArray1::from_vec(py, bcol(|b| b.heading)))?;
    beats.set_item("reference", PyArray1::from_vec(py, bcol(|b| b.reference)))?;
    beats.set_item("error", PyArray1::from_vec(py, bcol(|b| b.error)))?;
    beats.set_item("feedforward", PyArray1::from_vec(py, bcol(|b| b.feedforward)))?;
    beats.set_item("command", PyArray1::from_vec(py, bcol(|b| b.command)))?;
    beats.set_item("frequency", PyArray1::from_vec(py, bcol(|b| b.frequency)))?;
    beats.set_item("mean_heading", PyArray1::from_vec(py, bcol(|b| b.mean_heading)))?;
    beats.set_item("mean_speed", PyArray1::from_vec(py, bcol(|b| b.mean_speed)))?;
    beats
        .set_item("saturated", PyArray1::from_vec(py, run.beats.iter().map(|b| b.saturated).collect::<Vec<bool>>()))?;
    beats.set_item("leg", PyArray1::from_vec(py, run.beats.iter().map(|b| b.leg as i64).collect::<Vec<i64>>()))?;
    out.set_item("beats", beats)?;
    out.set_item("summary", serialise(py, &run.summary)?)?;
    out.set_item("controller", serialise(py, &run.design)?)?;
    Ok(out)
}

/// Calibration: the CLI's `fit` on a data file.
#[pyfunction]
#[pyo3(signature = (gait, preset, data, free, starts, body, body_preset, params=None, periodic=None))]
#[allow(clippy::too_many_arguments)]
fn fit(
    py: Python<'_>,
    gait: &str,
    preset: &str,
    data: std::path::PathBuf,
    free: Vec<String>,
    starts: usize,
    body: &str,
    body_preset: Option<&str>,
    params: Option<&Bound<'_, PyDict>>,
    periodic: Option<PeriodicSpec>,
) -> PyResult<Py<PyAny>> {
    let (model, base, idx) = fit_problem(gait, preset, &free, starts, body, body_preset, params)?;
    let periodic = periodic_setup(&model, &base, periodic)?;
    let table = fishturn::data::Table::read(&data).map_err(err)?;
    let problem = fishturn::fit::Problem { gait: &model, base, free: idx, rows: Vec::new(), starts, periodic };
    fit_table_with(py, problem, &table, preset, body_preset)
}

/// Calibration on named columns of text fields (the wrapper's dict or
/// DataFrame, each value as the CLI would read it from a file).
#[pyfunction]
#[pyo3(signature = (gait, preset, columns, free, starts, body, body_preset, params=None, periodic=None))]
#[allow(clippy::too_many_arguments)]
fn fit_columns(
    py: Python<'_>,
    gait: &str,
    preset: &str,
    columns: Vec<(String, Vec<String>)>,
    free: Vec<String>,
    starts: usize,
    body: &str,
    body_preset: Option<&str>,
    params: Option<&Bound<'_, PyDict>>,
    periodic: Option<PeriodicSpec>,
) -> PyResult<Py<PyAny>> {
    let (model, base, idx) = fit_problem(gait, preset, &free, starts, body, body_preset, params)?;
    let periodic = periodic_setup(&model, &base, periodic)?;
    let table = fishturn::data::Table::from_columns("data", columns).map_err(err)?;
    let problem = fishturn::fit::Problem { gait: &model, base, free: idx, rows: Vec::new(), starts, periodic };
    fit_table_with(py, problem, &table, preset, body_preset)
}

/// The fit's model, gait point and free parameters, checked before any data is read.
fn fit_problem(
    gait: &str,
    preset: &str,
    free: &[String],
    starts: usize,
    body: &str,
    body_preset: Option<&str>,
    params: Option<&Bound<'_, PyDict>>,
) -> PyResult<(Model, Vec<f64>, Vec<usize>)> {
    let (model, base) = point(gait, preset, body, body_preset, params)?;
    let g = &model;
    let mut idx = Vec::new();
    for name in free {
        let i = g.require(name).map_err(err)?;
        if idx.contains(&i) {
            return Err(err(format!("free: `{name}` is listed twice")));
        }
        idx.push(i);
    }
    if starts == 0 {
        return Err(err("starts: expected at least 1"));
    }
    Ok((model, base, idx))
}

/// Run the fit of `problem` on the experiments of `table` (GIL released): the
/// report, with the model and preset it was fitted on (as `fit --json` records
/// them, for `uncertainty=`).
fn fit_table_with(
    py: Python<'_>,
    mut problem: fishturn::fit::Problem<'_>,
    table: &fishturn::data::Table,
    preset: &str,
    body_preset: Option<&str>,
) -> PyResult<Py<PyAny>> {
    problem.rows = fishturn::fit::experiments_from_table(problem.gait, table).map_err(err)?;
    let report = py.detach(|| problem.fit()).map_err(err)?;
    let mut v = serde_json::to_value(&report).map_err(err)?;
    let g = problem.gait;
    if let Some(obj) = v.as_object_mut() {
        obj.insert("gait".into(), g.gait.name.into());
        obj.insert("body".into(), g.body.as_str().into());
        obj.insert("preset".into(), preset.into());
        let bp = g.is_planar().then(|| body_preset.unwrap_or(preset).to_string());
        obj.insert("body_preset".into(), bp.into());
        if let Some(s) = &problem.periodic {
            let body = g.body_of(&problem.base).map(|b| fishturn::simulate::Body { mass: b.mass, inertia: b.inertia });
            obj.insert("periodic_setup".into(), fishturn::periodic::setup_json(s, body));
        }
    }
    to_py(py, &v)
}

/// The steady turn of a measured trajectory: the CLI's `track`.
#[pyfunction]
#[pyo3(signature = (t, x, y, heading, skip, loss, heading_zero="y"))]
#[allow(clippy::too_many_arguments)]
fn track(
    py: Python<'_>,
    t: Vec<f64>,
    x: Vec<f64>,
    y: Vec<f64>,
    heading: Option<Vec<f64>>,
    skip: f64,
    loss: &str,
    heading_zero: &str,
) -> PyResult<Py<PyAny>> {
    use fishturn::track::{HeadingZero, Loss, Options, Trajectory};
    let n = t.len();
    if x.len() != n || y.len() != n || heading.as_ref().is_some_and(|h| h.len() != n) {
        return Err(err("t, x, y (and heading) must have the same length"));
    }
    for (name, col) in [("t", &t), ("x", &x), ("y", &y)].into_iter().chain(heading.as_ref().map(|h| ("heading", h))) {
        if let Some(i) = col.iter().position(|v| !v.is_finite()) {
            return Err(err(format!("{name}[{i}] = {}: expected a finite number", col[i])));
        }
    }
    if let Some(i) = (1..n).find(|&i| t[i] <= t[i - 1]) {
        return Err(err(format!("t[{i}] = {} does not increase (t[{}] = {})", t[i], i - 1, t[i - 1])));
    }
    if !(skip.is_finite() && skip >= 0.0) {
        return Err(err(format!("skip: expected a non-negative number of seconds, got {skip}")));
    }
    let loss = match loss {
        "linear" => Loss::Linear,
        "huber" => Loss::Huber,
        "cauchy" => Loss::Cauchy,
        other => return Err(err(format!("loss: expected \"linear\", \"huber\" or \"cauchy\", got {other:?}"))),
    };
    let heading_zero = match heading_zero {
        "y" => HeadingZero::Y,
        "x" => HeadingZero::X,
        other => return Err(err(format!("heading_zero: expected \"y\" or \"x\", got {other:?}"))),
    };
    let traj = Trajectory { t, x, y, heading };
    let rep = fishturn::track::track(&traj, &Options { skip, loss, heading_zero }).map_err(err)?;
    serialise(py, &rep)
}

/// Inverse design: the CLI's `design`.
#[pyfunction]
#[pyo3(signature = (gait, preset, targets, free, points, body, body_preset, params=None, uncertainty=None, tolerance="5%", periodic=None, limits=Vec::new(), minimise=None))]
#[allow(clippy::too_many_arguments)]
fn design(
    py: Python<'_>,
    gait: &str,
    preset: &str,
    targets: Vec<(String, f64)>,
    free: Vec<(String, Option<f64>, Option<f64>)>,
    points: usize,
    body: &str,
    body_preset: Option<&str>,
    params: Option<&Bound<'_, PyDict>>,
    uncertainty: Option<(String, String)>,
    tolerance: &str,
    periodic: Option<PeriodicSpec>,
    limits: Vec<(String, f64)>,
    minimise: Option<String>,
) -> PyResult<Py<PyAny>> {
    if periodic.is_some() && uncertainty.is_some() {
        return Err(err(
            "periodic=True: not with uncertainty= (the delta method's probabilities are the averaged roots')",
        ));
    }
    use fishturn::design::{Free, Limit, Objective, Target};
    let (model, mut base) = point(gait, preset, body, body_preset, params)?;
    let g = &model;
    let limits: Vec<Limit> = limits.into_iter().map(|(name, max)| Limit { name, max }).collect();
    for l in &limits {
        l.output(g).map_err(|e| err(format!("limit: {e}")))?;
    }
    let targets = targets
        .into_iter()
        .map(|(k, v)| match k.as_str() {
            "R" => Ok(Target::R(v)),
            "|R|" | "absR" => Ok(Target::AbsR(v)),
            "T1" => Ok(Target::T1(v)),
            other => Err(err(format!("target: unknown quantity `{other}` (expected R, |R| or T1)"))),
        })
        .collect::<PyResult<Vec<_>>>()?;
    let mut fr = Vec::new();
    for (name, lo, hi) in free {
        let i = g.require(&name).map_err(err)?;
        let p = &g.parameters[i];
        let (lo, hi) = (lo.unwrap_or(p.min), hi.unwrap_or(p.max));
        for v in [lo, hi] {
            g.check(i, v).map_err(err)?;
        }
        fr.push(Free { index: i, lo, hi });
    }
    if !(16..=1_000_000).contains(&points) {
        return Err(err(format!("points: expected 16 to 1000000, got {points}")));
    }
    if let Some(text) = minimise {
        let objective = match text.as_str() {
            "T1" => Objective::T1,
            "|R|" | "absR" => Objective::AbsR,
            other => {
                return Err(err(format!("minimise: `{other}`: expected T1 (the fastest turn) or |R| (the tightest)")))
            }
        };
        if !targets.is_empty() || uncertainty.is_some() {
            return Err(err("minimise: not with target= or uncertainty="));
        }
        let [f] = fr[..] else {
            return Err(err("minimise: takes one free parameter"));
        };
        let setup = periodic_setup(g, &base, periodic)?;
        let rep = py
            .detach(|| fishturn::design::optimise(g, &base, f, objective, &limits, points, setup.as_ref()))
            .map_err(err)?;
        return serialise(py, &rep);
    }
    fishturn::design::check_targets(&targets).map_err(|e| err(format!("target: {e}")))?;
    let tol = fishturn::uncertainty::tolerances(tolerance, &targets).map_err(|e| err(format!("tolerance: {e}")))?;
    let source = uncertainty.as_ref().map(|u| u.1.clone()).unwrap_or_default();
    let designed = fr.iter().map(|f| f.index).collect();
    let setup = periodic_setup(g, &base, periodic)?;
    let bound = calibration(g, &mut base, preset, body_preset, params, uncertainty, &[("free", designed)])?;
    let rep = py
        .detach(|| {
            fishturn::design::design_with(g, &base, &fr, &targets, points, setup.as_ref())
                .and_then(|rep| fishturn::design::apply_limits(g, &base, &fr, rep, &limits))
        })
        .map_err(err)?;
    let mut v = serde_json::to_value(&rep).map_err(err)?;
    if let (Some(b), Some(obj)) = (&bound, v.as_object_mut()) {
        let chances = fishturn::uncertainty::DesignChances::of(g, &base, &fr, &rep, &targets, &tol, b);
        obj.insert("uncertainty".into(), chances.json(b, &source, &tol));
    }
    to_py(py, &v)
}

/// A calibration checked and bound to a model (as `--uncertainty` binds it): the
/// fitted parameters' names, estimates and covariance.
#[pyfunction]
#[pyo3(signature = (gait, preset, body, body_preset, text, source))]
fn bind_calibration(
    py: Python<'_>,
    gait: &str,
    preset: &str,
    body: &str,
    body_preset: Option<&str>,
    text: &str,
    source: &str,
) -> PyResult<Py<PyAny>> {
    let (model, _) = point(gait, preset, body, body_preset, None)?;
    let cal = fishturn::uncertainty::Calibration::from_json(text, source).map_err(err)?;
    let b = cal.bind(&model, preset, body_preset).map_err(err)?;
    let n = b.names.len();
    let cov: Vec<Vec<f64>> = (0..n).map(|i| (0..n).map(|j| b.covariance[(i, j)]).collect()).collect();
    let v = serde_json::json!({ "names": b.names, "estimates": b.estimates, "covariance": cov });
    to_py(py, &v)
}

/// Run `f` in a rayon pool of `threads` threads (`None`: the global pool, all cores).
fn in_pool<T: Send>(threads: Option<usize>, f: impl FnOnce() -> T + Send) -> PyResult<T> {
    match threads {
        None => Ok(f()),
        Some(0) => Err(err("threads: expected at least 1")),
        Some(n) => {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(n).build().map_err(err)?;
            Ok(pool.install(f))
        }
    }
}

/// The sample matrix's columns (parameter names) and row-major values, checked.
fn samples_of(
    model: &Model,
    columns: &[String],
    values: &numpy::PyReadonlyArray2<'_, f64>,
) -> PyResult<(Vec<usize>, Vec<f64>)> {
    let shape = values.as_array().dim();
    if shape.1 != columns.len() {
        return Err(err(format!("samples: {} columns of values for {} parameter names", shape.1, columns.len())));
    }
    let mut idx = Vec::new();
    for c in columns {
        let i = model.require(c).map_err(err)?;
        if idx.contains(&i) {
            return Err(err(format!("samples: `{c}` is given twice")));
        }
        idx.push(i);
    }
    let flat: Vec<f64> = values.as_array().iter().copied().collect();
    Ok((idx, flat))
}

/// A named column of a batch's rows: its name and how to read it from a row.
type Column<T, X> = (&'static str, fn(&T) -> X);

/// Columns of a batch's rows, as numpy arrays in `d`.
fn put_columns<T, X: numpy::Element>(d: &Bound<'_, PyDict>, rows: &[T], cols: &[Column<T, X>]) -> PyResult<()> {
    for (name, get) in cols {
        d.set_item(*name, PyArray1::from_vec(d.py(), rows.iter().map(get).collect()))?;
    }
    Ok(())
}

/// The turn a fish settles into at every row of a sample matrix (`batch::steady`;
/// with `periodic`, also its exact periodic turn, `batch::steady_periodic`).
#[pyfunction]
#[pyo3(signature = (gait, preset, body, body_preset, columns, values, params=None, threads=None, periodic=false))]
#[allow(clippy::too_many_arguments)]
fn evaluate<'py>(
    py: Python<'py>,
    gait: &str,
    preset: &str,
    body: &str,
    body_preset: Option<&str>,
    columns: Vec<String>,
    values: numpy::PyReadonlyArray2<'py, f64>,
    params: Option<&Bound<'py, PyDict>>,
    threads: Option<usize>,
    periodic: bool,
) -> PyResult<Bound<'py, PyDict>> {
    use fishturn::batch::{steady, steady_periodic, Samples};
    let (model, base) = point(gait, preset, body, body_preset, params)?;
    if periodic && !model.is_planar() {
        return Err(err("periodic=True: the planar body only (body=\"planar\")"));
    }
    let (idx, flat) = samples_of(&model, &columns, &values)?;
    let samples = Samples { columns: &idx, values: &flat };
    samples.check(&model).map_err(|e| err(format!("samples: {e}")))?;
    let d = PyDict::new(py);
    let out = if periodic {
        let both = py.detach(|| in_pool(threads, || steady_periodic(&model, &base, &samples)))?.map_err(err)?;
        let exact: Vec<fishturn::batch::Periodic> = both.iter().map(|b| b.1).collect();
        put_columns(&d, &exact, &[("periodic_found", |s| s.found)])?;
        put_columns(
            &d,
            &exact,
            &[
                ("omega1_periodic", |s| s.omega1),
                ("v_periodic", |s| s.v),
                ("R_periodic", |s| s.radius),
                ("T1_periodic", |s| s.period),
            ],
        )?;
        both.into_iter().map(|b| b.0).collect()
    } else {
        py.detach(|| in_pool(threads, || steady(&model, &base, &samples)))?.map_err(err)?
    };
    put_columns(&d, &out, &[("found", |s| s.found)])?;
    put_columns(&d, &out, &[("settling", |s| s.settling as i64)])?;
    put_columns(&d, &out, &[("certified", |s| s.certified)])?;
    put_columns(
        &d,
        &out,
        &[
            ("omega1", |s| s.omega1),
            ("v", |s| s.v),
            ("R", |s| s.radius),
            ("T1", |s| s.period),
            ("u", |s| s.u),
            ("beta", |s| s.beta),
            ("speed", |s| s.speed),
        ],
    )?;
    Ok(d)
}

/// A time-domain run from every row of a sample matrix (`batch::runs`).
#[pyfunction]
#[pyo3(signature = (gait, preset, body, body_preset, columns, values, mass, inertia, initial, duration, drag, tolerance, sideslip, params=None, threads=None))]
#[allow(clippy::too_many_arguments)]
fn simulate_many<'py>(
    py: Python<'py>,
    gait: &str,
    preset: &str,
    body: &str,
    body_preset: Option<&str>,
    columns: Vec<String>,
    values: numpy::PyReadonlyArray2<'py, f64>,
    mass: Option<f64>,
    inertia: Option<f64>,
    initial: (f64, f64),
    duration: f64,
    drag: &str,
    tolerance: Option<f64>,
    sideslip: Option<(f64, f64)>,
    params: Option<&Bound<'py, PyDict>>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    use fishturn::batch::{runs, RunOptions, Samples};
    let (model, base) = point(gait, preset, body, body_preset, params)?;
    let (mass, inertia) = plant_body(model.body_of(&base), mass, inertia, sideslip.is_some())?;
    let (idx, flat) = samples_of(&model, &columns, &values)?;
    let samples = Samples { columns: &idx, values: &flat };
    if !(duration.is_finite() && duration > 0.0) {
        return Err(err(format!("duration: expected a positive number of seconds, got {duration}")));
    }
    let opts = RunOptions {
        body: fishturn::simulate::Body { mass, inertia },
        initial,
        duration,
        drag: parse_drag(drag)?,
        tolerance: tolerance.unwrap_or(fishturn::simulate::DEFAULT_TOLERANCE),
        sideslip,
    };
    let out = py
        .detach(|| in_pool(threads, || runs(&model, &base, &samples, &opts)))?
        .map_err(|e| err(format!("samples: {e}")))?;
    let d = PyDict::new(py);
    put_columns(&d, &out, &[("blew_up", |s| s.blew_up), ("settled", |s| s.settled)])?;
    put_columns(
        &d,
        &out,
        &[
            ("mean_omega1", |s| s.mean_omega1),
            ("mean_v", |s| s.mean_v),
            ("R", |s| s.radius),
            ("T1", |s| s.period),
            ("beta", |s| s.beta),
            ("settling_time", |s| s.settling_time),
        ],
    )?;
    Ok(d)
}

/// The compiled part of the `fishturn` package.
#[pymodule]
fn _fishturn(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(fin, m)?)?;
    m.add_function(wrap_pyfunction!(gaits, m)?)?;
    m.add_function(wrap_pyfunction!(bodies, m)?)?;
    m.add_function(wrap_pyfunction!(body_parameters, m)?)?;
    m.add_function(wrap_pyfunction!(coefficients, m)?)?;
    m.add_function(wrap_pyfunction!(steady_turns, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(follow, m)?)?;
    m.add_function(wrap_pyfunction!(fit, m)?)?;
    m.add_function(wrap_pyfunction!(fit_columns, m)?)?;
    m.add_function(wrap_pyfunction!(track, m)?)?;
    m.add_function(wrap_pyfunction!(design, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(bind_calibration, m)?)?;
    m.add_function(wrap_pyfunction!(simulate_many, m)?)?;
    m.add("DEFAULT_TOLERANCE", fishturn::simulate::DEFAULT_TOLERANCE)?;
    m.add("MAX_BEAT_RATIO", fishturn::turns::MAX_BEAT_RATIO)?;
    m.add("PERIODIC_ACCURACY", fishturn::periodic::DEFAULT_ACCURACY)?;
    Ok(())
}
