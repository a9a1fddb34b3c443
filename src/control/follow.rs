//! Closed-loop runs: a task, the controller that changes one gait parameter at
//! every beat boundary (and, holding a speed, the frequency), and the
//! time-domain model it steers. Derivation and studies in `docs/control.md`.
//!
//! At each beat boundary `t_k` the controller forms the beat-mean turn rate
//! `ω̄ = (ψ_k − ψ_{k−1})/h` and the heading `ψ̂`: the last beat's mean heading
//! advanced by `ω̄ h/2` (the head's wobble within a beat is the gait's). It sets
//! the parameter `p` for the next beat:
//!
//! `p = p_ff + (k_p e + k_i ∫e + k_d (ω̄_r − ω̄)) / K`, clamped to the map's range,
//!
//! with `e = ψ_r − ψ̂` the heading error, `ω̄_r` the reference's turn rate over
//! the last beat, `K = dω1/dp` the map's slope at straight swimming and `p_ff`
//! the feedforward: the parameter whose steady turn (the map) is the turn rate
//! the reference asks for over the next beat, lag included. For a path the
//! reference is the heading of integral line-of-sight guidance, which absorbs a
//! sideslip's drift. The integral is frozen while the command is held at a limit
//! and the error pushes it further (anti-windup). The gains place the poles of the
//! linearised yaw loop `T s³ + (1 + k_d) s² + k_p s + k_i` at `−λ = −ω0/20`
//! ([`design_gains`]), `T` the yaw time constant of the averaged model at
//! straight swimming.

use std::f64::consts::{PI, TAU};

use serde::Serialize;

use super::map::{MapError, SpeedMap, TurnMap};
use crate::fin_swim::{integrate_beat, FinLoads, FreeFin, SwimError, STEPS_PER_BEAT};
use crate::gait::GaitSpec;
use crate::simulate::{integrate, Counts, Model, Options, OptionsError, SlipModel, State, Step};

/// What the controller is asked to do.
#[derive(Debug, Clone, PartialEq)]
pub enum Task {
    /// Turn to and hold a heading (rad; the turn goes the shorter way).
    Heading(f64),
    /// Hold a turn rate (rad/s).
    TurnRate(f64),
    /// Orbit at signed radius `radius` (m; the sign of the turn rate, as `R`)
    /// about `centre` (default: the centre of the circle tangent to the start).
    Circle {
        /// Signed radius.
        radius: f64,
        /// Centre `(x, z)` (m).
        centre: Option<(f64, f64)>,
    },
    /// Follow the polyline from the start through the waypoints `(x, z)` (m).
    Waypoints(Vec<(f64, f64)>),
}

impl Task {
    /// The task's name.
    pub fn name(&self) -> &'static str {
        match self {
            Task::Heading(_) => "heading",
            Task::TurnRate(_) => "turn-rate",
            Task::Circle { .. } => "circle",
            Task::Waypoints(_) => "waypoints",
        }
    }
}

/// Feedback gains in turn-rate units: the correction `k_p e + k_i ∫e + k_d (ω̄_r − ω̄)`
/// (rad/s) is divided by the map's slope `K` to become a change of the parameter.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Gains {
    /// Proportional gain on the heading error (1/s).
    pub kp: f64,
    /// Integral gain (1/s²).
    pub ki: f64,
    /// Gain on the turn-rate error (dimensionless).
    pub kd: f64,
}

/// The gains for the linearised yaw loop `T s³ + (1 + k_d) s² + k_p s + k_i`, and
/// `λ = ω0/20` (the command holds for a beat and the heading is a beat's mean, so
/// the loop stays an order of magnitude below the beat): its three poles at `−λ`
/// where the yaw lags enough to need rate damping (`3λT ≥ 1`, `k_d ≥ 0`); else, a
/// PI (`k_d = 0`) with two poles at `−λ` and the third at `−(1/T − 2λ)`, faster.
pub fn design_gains(yaw_time_constant: f64, beat: f64) -> (Gains, f64) {
    let t = yaw_time_constant;
    let lambda = TAU / beat / 20.0;
    let gains = if 3.0 * lambda * t >= 1.0 {
        Gains { kp: 3.0 * lambda * lambda * t, ki: lambda.powi(3) * t, kd: 3.0 * lambda * t - 1.0 }
    } else {
        Gains { kp: 2.0 * lambda - 3.0 * lambda * lambda * t, ki: lambda * lambda * (1.0 - 2.0 * lambda * t), kd: 0.0 }
    };
    (gains, lambda)
}

/// How the controller is set up.
#[derive(Debug, Clone, PartialEq)]
pub struct FollowOptions {
    /// The task.
    pub task: Task,
    /// Index of the gait parameter the controller sets.
    pub actuate: usize,
    /// The range it may set (within the parameter's declared range).
    pub limits: (f64, f64),
    /// Whether the map's feedforward is used (else the feedback alone, about
    /// straight swimming).
    pub feedforward: bool,
    /// Gains (`None`: [`design_gains`]).
    pub gains: Option<Gains>,
    /// The gait values the controller's map and gains are built with (`None`:
    /// the plant's; a different drag coefficient studies a wrong model).
    pub map_values: Option<Vec<f64>>,
    /// Look-ahead distance of the line-of-sight guidance (m; `None`: the default
    /// of [`Design`]).
    pub lookahead: Option<f64>,
    /// Acceptance radius of a waypoint (m; `None`: half the look-ahead).
    pub acceptance: Option<f64>,
    /// Half-width of the band the heading must stay in to count as settled (rad).
    pub band: f64,
    /// Hold the forward speed with the beat frequency while the actuated
    /// parameter steers (`None`: the frequency stays the gait's).
    pub speed: Option<SpeedHold>,
    /// Build the maps from the steady turns of this free planar body (`None`:
    /// the paper's model); the gains then use its mass and inertia with its
    /// added mass `m_z` and added inertia `J_a`.
    pub map_body: Option<crate::body::Body>,
}

impl FollowOptions {
    /// A controller for `task` that sets the parameter `actuate` within `limits`,
    /// the rest by default: the map's feedforward on, the designed gains, the map
    /// and gains built with the plant's values on the paper's model, the default
    /// look-ahead, acceptance radius and settling band ([`DEFAULT_BAND`]), the
    /// frequency left the gait's.
    pub fn new(task: Task, actuate: usize, limits: (f64, f64)) -> FollowOptions {
        FollowOptions {
            task,
            actuate,
            limits,
            feedforward: true,
            gains: None,
            map_values: None,
            lookahead: None,
            acceptance: None,
            band: DEFAULT_BAND,
            speed: None,
            map_body: None,
        }
    }
}

/// A speed held by the beat frequency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedHold {
    /// The speed (m/s, forward).
    pub target: f64,
    /// The frequencies it may set (Hz).
    pub limits: (f64, f64),
}

/// Heading maps at this many frequencies over the speed loop's limits.
pub const FREQUENCY_MAPS: usize = 9;

/// The speed loop as designed: `f = f_ff + (k_p e_v + k_i ∫e_v)/K_v`, `e_v` the
/// speed's error over the last beat, `K_v = dv/df`, the gains placing the two
/// poles of the linearised surge loop `T_v s² + (1 + k_p) s + k_i` at `−λ_v`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpeedDesign {
    /// The speed asked for (m/s).
    pub target: f64,
    /// The straight speed over the frequency at straight swimming's bias.
    pub map: SpeedMap,
    /// The feedforward frequency (Hz), and whether the target is beyond the map.
    pub frequency: f64,
    /// Whether the target speed is beyond the map at the limits.
    pub saturated: bool,
    /// `K_v = dv/df` there (m).
    pub slope: f64,
    /// The surge time constant `T_v` of the averaged model there (s).
    pub time_constant: f64,
    /// `λ_v = 2π f/20` at the feedforward frequency (1/s).
    pub lambda: f64,
    /// Proportional gain (dimensionless: m/s of correction per m/s of error).
    pub kp: f64,
    /// Integral gain (1/s).
    pub ki: f64,
    /// The frequencies of the heading maps, which the heading loop interpolates
    /// between at each beat's frequency.
    pub map_frequencies: Vec<f64>,
    /// The frequency limits (Hz).
    pub limits: (f64, f64),
    #[serde(skip)]
    maps: Vec<TurnMap>,
}

/// The gains of a first-order lag `T_v` closed by a PI at `−λ`: two poles at
/// `−λ` where `2λT_v ≥ 1`, else `k_p = 0` and poles at `−λ`, `−(1/T_v − λ)`.
pub fn design_speed_gains(time_constant: f64, lambda: f64) -> (f64, f64) {
    let t = time_constant;
    if 2.0 * lambda * t >= 1.0 {
        (2.0 * lambda * t - 1.0, lambda * lambda * t)
    } else {
        (0.0, lambda * (1.0 - lambda * t))
    }
}

/// Default settling band: 2°.
pub const DEFAULT_BAND: f64 = 2.0 * PI / 180.0;

/// The controller as designed for a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Design {
    /// The steady-turn map.
    pub map: TurnMap,
    /// The parameter of straight swimming (the map's zero turn rate, else the
    /// gait's own value).
    pub neutral: f64,
    /// The map's slope `K = dω1/dp` there (rad/s per unit of the parameter).
    pub slope: f64,
    /// The speed of straight swimming there (m/s).
    pub speed: f64,
    /// The yaw time constant `T` of the averaged model at straight swimming (s).
    pub yaw_time_constant: f64,
    /// The closed loop's (double or triple) pole `−λ = −ω0/20` (1/s) the designed gains place.
    pub lambda: f64,
    /// The gains used.
    pub gains: Gains,
    /// Whether they are the designed ones.
    pub designed: bool,
    /// The reference's largest turn rate (rad/s): 80 % of the map's smaller
    /// extreme rate.
    pub rate_limit: f64,
    /// The tightest steady radius of the map (m).
    pub min_radius: f64,
    /// Look-ahead of the line-of-sight guidance (m): `max(4 U/λ, 2 R_min)` by default.
    pub lookahead: f64,
    /// Acceptance radius of a waypoint (m).
    pub acceptance: f64,
    /// Gain `κ = U/4` of the guidance's integral (m/s): the linearised
    /// cross-track dynamics `Δ² s² + U Δ s + U κ` are critically damped.
    pub kappa: f64,
    /// Whether the feedforward is used.
    pub feedforward: bool,
    /// The speed loop, if the speed is held.
    pub speed_hold: Option<SpeedDesign>,
}

/// A closed-loop run that cannot be made, found before any work.
#[derive(Debug, Clone, PartialEq)]
pub enum FollowError {
    /// The plant's options.
    Options(OptionsError),
    /// The map.
    Map(MapError),
    /// A quantity of the task that must be finite (and maybe positive) is not.
    Task(String),
    /// Waypoint `i` (0-based) is too close to the point before it.
    TooClose {
        /// Its index.
        index: usize,
        /// The distance to the point before (m).
        distance: f64,
        /// The least distance allowed (m).
        least: f64,
    },
}

impl std::fmt::Display for FollowError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FollowError::Options(e) => write!(f, "{e}"),
            FollowError::Map(e) => write!(f, "{e}"),
            FollowError::Task(why) => write!(f, "{why}"),
            FollowError::TooClose { index, distance, least } => write!(
                f,
                "waypoint {index} is {distance:.4} m from the point before it: closer than the fish can turn and \
                 acquire the leg (at least {least:.4} m: twice the larger of the tightest steady radius and the \
                 acceptance radius)"
            ),
        }
    }
}

impl std::error::Error for FollowError {}

impl From<OptionsError> for FollowError {
    fn from(e: OptionsError) -> Self {
        FollowError::Options(e)
    }
}

impl From<MapError> for FollowError {
    fn from(e: MapError) -> Self {
        FollowError::Map(e)
    }
}

/// One beat of the closed loop, as the controller saw it at its start.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Beat {
    /// Start of the beat (s).
    pub t: f64,
    /// Heading `ψ` at the boundary (rad, unwrapped).
    pub heading: f64,
    /// The heading the controller closes on: the last beat's mean heading advanced
    /// by half a beat at its mean turn rate (at the first beat, `ψ`) (rad).
    pub measured: f64,
    /// The reference heading, or for a path the guidance's heading (rad).
    pub reference: f64,
    /// Error `reference − measured` (rad).
    pub error: f64,
    /// The feedforward value of the parameter.
    pub feedforward: f64,
    /// The parameter commanded for this beat.
    pub command: f64,
    /// Whether the command was held at a limit.
    pub saturated: bool,
    /// The path leg being followed (waypoints: 0 from the start to the first).
    pub leg: usize,
    /// The heading averaged over the beat (rad; over the time reached if the run
    /// ends within it).
    pub mean_heading: f64,
    /// The beat's frequency (Hz): the gait's, or the speed loop's command.
    pub frequency: f64,
    /// Whether the speed loop's frequency was held at a limit.
    pub frequency_saturated: bool,
    /// The beat's mean speed along the heading (m/s).
    pub mean_speed: f64,
}

/// One sample of the closed-loop trajectory.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Sample {
    /// Time (s).
    pub t: f64,
    /// Inertial x of O′ (m).
    pub x: f64,
    /// Inertial z of O′ (m).
    pub z: f64,
    /// Heading (rad).
    pub heading: f64,
    /// Speed along the heading (m/s).
    pub v: f64,
    /// Turn rate (rad/s).
    pub omega1: f64,
    /// Lateral velocity (m/s), with sideslip.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub u: Option<f64>,
    /// The commanded parameter in effect.
    pub command: f64,
    /// The reference of the beat the sample is in (rad).
    pub reference: f64,
    /// The beat frequency in effect, when the speed loop sets it (Hz).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub frequency: Option<f64>,
    /// Path tasks: signed cross-track error (m; circle: distance from the centre
    /// minus the radius, waypoints: from the current leg).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cross_track: Option<f64>,
}

/// A waypoint's fate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Waypoint {
    /// Position `(x, z)` (m).
    pub at: (f64, f64),
    /// When the fish came within the acceptance radius (s), if it did.
    pub reached: Option<f64>,
    /// Whether it was passed without being reached (the leg switched when the
    /// fish went beyond it along the leg).
    pub missed: bool,
}

/// What a closed-loop run achieved.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FollowSummary {
    /// The task's name.
    pub task: &'static str,
    /// Time simulated (s).
    pub duration: f64,
    /// Beats simulated.
    pub beats: usize,
    /// Whether the motion blew up.
    pub blew_up: bool,
    /// Beats whose command was held at a limit.
    pub saturated_beats: usize,
    /// The commanded parameter's least and largest value.
    pub command_range: (f64, f64),
    /// What the task asks for that the map cannot give at the limits (a turn
    /// tighter than the gait can make), if anything.
    pub infeasible: Option<String>,
    /// Heading: the target (rad, unwrapped).
    pub target: Option<f64>,
    /// Heading: the end of the first beat from which every beat's mean heading is
    /// within the band (s).
    pub settling_time: Option<f64>,
    /// Heading: the beats up to then.
    pub settling_beats: Option<usize>,
    /// Heading: the largest excursion of a beat's mean heading beyond the target,
    /// over the step (≥ 0).
    pub overshoot: Option<f64>,
    /// Heading: the target minus the last beat's mean heading (rad).
    pub final_error: Option<f64>,
    /// Heading: the heading's peak-to-peak within the last whole beat (rad): the
    /// head's wobble, which the gait makes and no controller acting once per beat
    /// removes.
    pub wobble: Option<f64>,
    /// Heading and turn rate: the RMS of the error from the reference at the
    /// beat boundaries (rad).
    pub rms_error: Option<f64>,
    /// Heading and turn rate: its largest absolute value (rad).
    pub max_error: Option<f64>,
    /// Turn rate: the time from which every beat's mean turn rate is within 2 %
    /// of the command (s).
    pub rate_settling_time: Option<f64>,
    /// Turn rate: the mean over the last 10 beats (rad/s).
    pub mean_rate: Option<f64>,
    /// Turn rate: its error relative to the command.
    pub rate_error: Option<f64>,
    /// Circle: the radius of the circle fitted to the second half of the run (m).
    pub measured_radius: Option<f64>,
    /// Circle: its error relative to the commanded radius.
    pub radius_error: Option<f64>,
    /// Paths: RMS cross-track error (m; circle: over the second half, waypoints:
    /// until the last waypoint).
    pub rms_cross_track: Option<f64>,
    /// Paths: largest absolute cross-track error over the same samples (m).
    pub max_cross_track: Option<f64>,
    /// Waypoints: each one's fate.
    pub waypoints: Vec<Waypoint>,
    /// Speed held: the mean speed over the last 10 beats (m/s).
    pub mean_speed: Option<f64>,
    /// Speed held: its error relative to the target.
    pub speed_error: Option<f64>,
    /// Speed held: the time from which every beat's mean speed is within 2 % of
    /// the target (s).
    pub speed_settling_time: Option<f64>,
    /// Speed held: the commanded frequency's least and largest value (Hz).
    pub frequency_range: Option<(f64, f64)>,
    /// Speed held: beats whose frequency was held at a limit.
    pub frequency_saturated_beats: usize,
    /// Integration counts.
    pub counts: Counts,
}

/// A closed-loop run.
#[derive(Debug, Clone, PartialEq)]
pub struct Follow {
    /// The controller.
    pub design: Design,
    /// The beats.
    pub beats: Vec<Beat>,
    /// The trajectory.
    pub samples: Vec<Sample>,
    /// Summary.
    pub summary: FollowSummary,
}

fn wrap(a: f64) -> f64 {
    let r = (a + PI).rem_euclid(TAU) - PI;
    if r == -PI {
        PI
    } else {
        r
    }
}

/// The body the gains are designed for: the plant's mass and inertia, with a
/// planar map's added mass along the heading and added inertia (its surge and
/// yaw at straight swimming, where sway does not couple in).
fn design_body(plant: &Options, opts: &FollowOptions) -> crate::simulate::Body {
    match &opts.map_body {
        None => plant.body,
        Some(b) => crate::simulate::Body { mass: plant.body.mass + b.m_z, inertia: plant.body.inertia + b.j_a },
    }
}

/// Design the controller for gait `g` at `values` driving the body of `plant`.
pub fn design(g: &GaitSpec, values: &[f64], plant: &Options, opts: &FollowOptions) -> Result<Design, FollowError> {
    let mv = opts.map_values.as_deref().unwrap_or(values);
    let (lo, hi) = opts.limits;
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        return Err(FollowError::Task(format!("the limits [{lo}, {hi}] are not an interval")));
    }
    let map = TurnMap::build_for(g, mv, opts.actuate, (lo, hi), opts.map_body.as_ref())?;
    let neutral = map.neutral().unwrap_or(map.start);
    let slope = map.slope_at(neutral);
    if !(slope.is_finite() && slope != 0.0) {
        return Err(FollowError::Map(MapError::Flat(map.name)));
    }
    let speed = map.speed_at(neutral);
    let mut at = mv.to_vec();
    at[opts.actuate] = neutral;
    let model = Model::new(g, &at, design_body(plant, opts), plant.drag);
    let a = model.linearisation(speed, map.rate_at(neutral), true);
    let yaw_time_constant = -1.0 / a[1][1];
    if !(yaw_time_constant.is_finite() && yaw_time_constant > 0.0) {
        return Err(FollowError::Task(format!(
            "the averaged yaw motion at straight swimming is not damped (time constant {yaw_time_constant} s): \
             no gains can be designed; give --gains"
        )));
    }
    let f = at[g.index("f").expect("a common parameter")];
    let (designed_gains, lambda) = design_gains(yaw_time_constant, 1.0 / f);
    let gains = opts.gains.unwrap_or(designed_gains);
    let (wl, wh) = map.rate_range();
    let rate_limit = 0.8 * wl.abs().min(wh.abs()).max(0.0);
    let (kl, kh) = map.curvature_range();
    let min_radius = 1.0 / kl.abs().max(kh.abs());
    let lookahead = opts.lookahead.unwrap_or((4.0 * speed.abs() / lambda).max(2.0 * min_radius));
    let acceptance = opts.acceptance.unwrap_or(0.5 * lookahead);
    let speed_hold = match opts.speed {
        None => None,
        Some(hold) => Some(design_speed(g, mv, plant, opts, hold, neutral)?),
    };
    Ok(Design {
        map,
        neutral,
        slope,
        speed,
        yaw_time_constant,
        lambda,
        gains,
        designed: opts.gains.is_none(),
        rate_limit,
        min_radius,
        lookahead,
        acceptance,
        kappa: 0.25 * speed.abs(),
        feedforward: opts.feedforward,
        speed_hold,
    })
}

/// The speed loop and the heading maps at [`FREQUENCY_MAPS`] frequencies.
fn design_speed(
    g: &GaitSpec,
    mv: &[f64],
    plant: &Options,
    opts: &FollowOptions,
    hold: SpeedHold,
    neutral: f64,
) -> Result<SpeedDesign, FollowError> {
    let fi = g.index("f").expect("a common parameter");
    if opts.actuate == fi {
        return Err(FollowError::Task(
            "the frequency cannot both steer and hold the speed: actuate another parameter".into(),
        ));
    }
    let (lo, hi) = hold.limits;
    if !(hold.target.is_finite() && hold.target > 0.0) {
        return Err(FollowError::Task(format!("the speed must be positive and finite, got {}", hold.target)));
    }
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        return Err(FollowError::Task(format!("the frequency limits [{lo}, {hi}] are not an interval")));
    }
    for x in [lo, hi] {
        g.check(fi, x).map_err(|e| FollowError::Task(format!("the frequency limits: {e}")))?;
    }
    let mut at = mv.to_vec();
    at[opts.actuate] = neutral;
    let map = SpeedMap::build(g, &at, fi, (lo, hi), opts.map_body.as_ref())?;
    let (frequency, saturated) = map.frequency_for(hold.target);
    let slope = map.slope_at(frequency);
    at[fi] = frequency;
    let v = crate::control::map::interpolate(&map.frequency, &map.speed, frequency);
    let a = Model::new(g, &at, design_body(plant, opts), plant.drag).linearisation(v, 0.0, true);
    let time_constant = -1.0 / a[0][0];
    if !(time_constant.is_finite() && time_constant > 0.0 && slope > 0.0) {
        return Err(FollowError::Task(format!(
            "the averaged surge at {frequency} Hz is not damped (time constant {time_constant} s) or does not \
             speed up with the frequency: no speed loop can be designed"
        )));
    }
    let lambda = TAU * frequency / 20.0;
    let (kp, ki) = design_speed_gains(time_constant, lambda);
    let p = &g.parameters[opts.actuate];
    let mut maps = Vec::with_capacity(FREQUENCY_MAPS);
    let mut map_frequencies = Vec::with_capacity(FREQUENCY_MAPS);
    for k in 0..FREQUENCY_MAPS {
        let f = lo + (hi - lo) * k as f64 / (FREQUENCY_MAPS - 1) as f64;
        let mut v = mv.to_vec();
        v[fi] = f;
        v[opts.actuate] = neutral;
        let m = TurnMap::build(g, &v, opts.actuate, opts.limits)
            .map_err(|e| FollowError::Task(format!("the heading map at f = {f} Hz ({} {}): {e}", p.name, neutral)))?;
        maps.push(m);
        map_frequencies.push(f);
    }
    Ok(SpeedDesign {
        target: hold.target,
        map,
        frequency,
        saturated,
        slope,
        time_constant,
        lambda,
        kp,
        ki,
        map_frequencies,
        limits: hold.limits,
        maps,
    })
}

impl SpeedDesign {
    /// The heading maps bracketing frequency `f` and the weight of the upper one.
    fn bracket(&self, f: f64) -> (&TurnMap, &TurnMap, f64) {
        let fs = &self.map_frequencies;
        let n = fs.len();
        let i = fs.partition_point(|&x| x < f).clamp(1, n - 1);
        let w = ((f - fs[i - 1]) / (fs[i] - fs[i - 1])).clamp(0.0, 1.0);
        (&self.maps[i - 1], &self.maps[i], w)
    }
}

/// The default length of a run (s): heading and turn rate 200 beats, a circle
/// five orbits at the straight speed, waypoints three times the path's length at
/// it plus 200 beats (the run ends at the last waypoint).
pub fn default_duration(task: &Task, d: &Design, beat: f64) -> f64 {
    let speed = d.speed.abs().max(1e-6);
    match task {
        Task::Circle { radius, .. } => 5.0 * TAU * radius.abs() / speed,
        Task::Waypoints(p) => {
            let mut length = 0.0;
            let mut at = (0.0, 0.0);
            for &q in p {
                length += (q.0 - at.0).hypot(q.1 - at.1);
                at = q;
            }
            3.0 * length / speed + 200.0 * beat
        }
        _ => 200.0 * beat,
    }
}

/// Check the task before any work.
fn check_task(task: &Task, d: &Design) -> Result<(), FollowError> {
    let finite = |what: &str, x: f64| {
        if x.is_finite() {
            Ok(())
        } else {
            Err(FollowError::Task(format!("{what} must be finite, got {x}")))
        }
    };
    match task {
        Task::Heading(h) => finite("the heading", *h)?,
        Task::TurnRate(w) => finite("the turn rate", *w)?,
        Task::Circle { radius, centre } => {
            finite("the circle's radius", *radius)?;
            if *radius == 0.0 {
                return Err(FollowError::Task("the circle's radius must not be zero".into()));
            }
            if let Some((x, z)) = centre {
                finite("the centre's x", *x)?;
                finite("the centre's z", *z)?;
            }
        }
        Task::Waypoints(points) => {
            if points.is_empty() {
                return Err(FollowError::Task("no waypoints".into()));
            }
            let least = 2.0 * d.min_radius.max(d.acceptance);
            let mut before = (0.0, 0.0);
            for (i, &(x, z)) in points.iter().enumerate() {
                finite(&format!("waypoint {i}'s x"), x)?;
                finite(&format!("waypoint {i}'s z"), z)?;
                let distance = (x - before.0).hypot(z - before.1);
                if distance < least {
                    return Err(FollowError::TooClose { index: i, distance, least });
                }
                before = (x, z);
            }
        }
    }
    for (what, x) in [("the look-ahead", d.lookahead), ("the acceptance radius", d.acceptance)] {
        if !(x.is_finite() && x > 0.0) {
            return Err(FollowError::Task(format!("{what} must be positive and finite, got {x}")));
        }
    }
    for (what, x) in [("k_p", d.gains.kp), ("k_i", d.gains.ki), ("k_d", d.gains.kd)] {
        if !(x.is_finite() && x >= 0.0) {
            return Err(FollowError::Task(format!("the gain {what} must be non-negative and finite, got {x}")));
        }
    }
    Ok(())
}

/// The reference heading of the heading and turn-rate tasks: a critically
/// damped second-order model (natural frequency λ) with its rate limited, or a
/// first-order approach of the rate to the commanded one.
#[derive(Debug, Clone, Copy)]
struct Reference {
    psi: f64,
    rate: f64,
}

impl Reference {
    /// Advance by `h` seconds (64 semi-implicit Euler substeps).
    fn advance(&mut self, task: &Task, target: f64, lambda: f64, limit: f64, h: f64) {
        let n = 64;
        let dt = h / n as f64;
        for _ in 0..n {
            let acc = match task {
                Task::Heading(_) => lambda * lambda * (target - self.psi) - 2.0 * lambda * self.rate,
                _ => lambda * (target - self.rate),
            };
            self.rate += dt * acc;
            if matches!(task, Task::Heading(_)) {
                self.rate = self.rate.clamp(-limit, limit);
            }
            self.psi += dt * self.rate;
        }
    }
}

/// Run gait `g` at `values` in closed loop: `plant` is the time-domain model
/// (body, initial state, duration, sampling, drag law, tolerance, sideslip), the
/// initial heading 0 at the origin. With the gait `fin` the fin's shape is the one
/// it has on a held body (the gait's steady-turn assumption);
/// [`follow_free_fin`] integrates its own dynamics instead.
pub fn follow(g: &GaitSpec, values: &[f64], plant: &Options, opts: &FollowOptions) -> Result<Follow, FollowError> {
    let d = prepare(g, values, plant, opts)?;
    let fi = g.index("f").expect("a common parameter");
    let ci = g.index("c").expect("a common parameter");
    let (v0, w0) = plant.initial;
    Ok(match plant.sideslip {
        None => {
            let scale = |vals: &[f64]| {
                let (f, ell) = (vals[fi], vals[ci].max(1e-3));
                [ell, ell, 1.0, ell * f, f, ell]
            };
            let beat = |vals: &[f64], y: &State<6>, (span, h): (f64, f64), step: &mut dyn FnMut(&Step<6>)| {
                let model = Model::new(g, vals, plant.body, plant.drag);
                integrate(|t, y| model.rate(t, y), *y, span, h, (plant.tolerance, scale(vals)), step, |_, _, _| {})
            };
            closed_loop(g, values, plant, opts, d, [0.0, 0.0, 0.0, v0, w0, 0.0], beat)
        }
        Some(slip) => {
            let scale = |vals: &[f64]| {
                let (f, ell) = (vals[fi], vals[ci].max(1e-3));
                [ell, ell, 1.0, ell * f, f, ell, ell * f, ell]
            };
            let beat = |vals: &[f64], y: &State<8>, (span, h): (f64, f64), step: &mut dyn FnMut(&Step<8>)| {
                let model = SlipModel::new(g, vals, plant.body, plant.drag, slip);
                integrate(|t, y| model.rate(t, y), *y, span, h, (plant.tolerance, scale(vals)), step, |_, _, _| {})
            };
            closed_loop(g, values, plant, opts, d, [0.0, 0.0, 0.0, v0, w0, 0.0, slip.initial_u, 0.0], beat)
        }
    })
}

/// [`follow`] of the gait `fin` at `values` with the fin free: its own dynamics
/// integrated together with the body's ([`crate::fin_swim`]), `steps` equal
/// Radau IIA steps per beat, the fin loaded by `loads`. The fin starts in its periodic state on the held
/// body; its modal state carries from beat to beat while the controller changes
/// the command, in the discretisation of the start. The controller's map is the
/// gait's, built on the anchored fin as for every gait.
pub fn follow_free_fin(
    values: &[f64],
    plant: &Options,
    opts: &FollowOptions,
    steps: usize,
    loads: FinLoads,
) -> Result<Follow, FollowError> {
    let g: &GaitSpec = &crate::fin_gait::SPEC;
    if !(STEPS_PER_BEAT.0..=STEPS_PER_BEAT.1).contains(&steps) {
        return Err(FollowError::Task(SwimError::Steps(steps).to_string()));
    }
    let d = prepare(g, values, plant, opts)?;
    // every command the controller may set is a fin that exists
    for limit in [opts.limits.0, opts.limits.1] {
        let mut vals = values.to_vec();
        vals[opts.actuate] = limit;
        crate::fin_gait::fin_params(&vals)
            .check()
            .map_err(|e| FollowError::Task(format!("the fin at {} = {limit}: {e}", g.parameters[opts.actuate].name)))?;
    }
    let first = FreeFin::new(values, plant).map_err(|e| FollowError::Task(format!("the fin: {e}")))?.with_loads(loads);
    let (v0, w0) = plant.initial;
    Ok(match plant.sideslip {
        None => closed_loop(g, values, plant, opts, d, [0.0, 0.0, 0.0, v0, w0, 0.0], free_beat(first, plant, steps)),
        Some(slip) => closed_loop(
            g,
            values,
            plant,
            opts,
            d,
            [0.0, 0.0, 0.0, v0, w0, 0.0, slip.initial_u, 0.0],
            free_beat(first, plant, steps),
        ),
    })
}

/// The beats of the free fin: the model retargeted to each beat's values (kept
/// while they do not change), the fin's state carried across.
#[allow(clippy::type_complexity)]
fn free_beat<const N: usize>(
    first: FreeFin,
    plant: &Options,
    steps: usize,
) -> impl FnMut(&[f64], &State<N>, (f64, f64), &mut dyn FnMut(&Step<N>)) -> (Counts, Option<f64>) + '_ {
    let held = first.held_start();
    let mut fin = (held.0.to_vec(), held.1.to_vec());
    let mut model: Option<(Vec<f64>, FreeFin)> = None;
    move |vals, y, times, step| {
        if model.as_ref().is_none_or(|(v, _)| v.as_slice() != vals) {
            match first.retarget(vals, plant) {
                Ok(m) => model = Some((vals.to_vec(), m)),
                // the limits were checked up front: a fin that cannot be built ends the run
                Err(_) => return (Counts::default(), Some(0.0)),
            }
        }
        let (_, m) = model.as_mut().expect("a model for this beat");
        integrate_beat(m, vals, y, &mut fin, times, plant.tolerance, steps, step)
    }
}

/// The checks and the controller's design common to both plants.
fn prepare(g: &GaitSpec, values: &[f64], plant: &Options, opts: &FollowOptions) -> Result<Design, FollowError> {
    let fi = g.index("f").expect("a common parameter");
    plant.check(values[fi])?;
    g.check(opts.actuate, opts.limits.0).map_err(|e| FollowError::Task(format!("the lower limit: {e}")))?;
    g.check(opts.actuate, opts.limits.1).map_err(|e| FollowError::Task(format!("the upper limit: {e}")))?;
    if !(opts.band.is_finite() && opts.band > 0.0) {
        return Err(FollowError::Task(format!("the settling band must be positive, got {}", opts.band)));
    }
    let d = design(g, values, plant, opts)?;
    check_task(&opts.task, &d)?;
    if opts.actuate == fi {
        let (lo, hi) = d.map.range();
        if lo <= 0.0 || !hi.is_finite() {
            return Err(FollowError::Task("the frequency's limits must be positive".into()));
        }
    }
    Ok(d)
}

/// A path's geometry at the fish: the path's direction, the side the heading
/// turns to close a positive cross-track error, the turn rate of the path at the
/// fish's speed and the cross-track error.
struct Guide {
    path: f64,
    sense: f64,
    rate: f64,
    cross_track: f64,
}

impl Guide {
    /// The heading of integral line-of-sight guidance (Børhaug, Pavlov & Pettersen
    /// 2008): `path + sense·atan((e + κ y)/Δ)`, `y` the guidance's integral state.
    fn heading(&self, lookahead: f64, kappa: f64, y: f64) -> f64 {
        self.path + self.sense * ((self.cross_track + kappa * y) / lookahead).atan()
    }

    /// The rate of the integral state: `Δ e / (Δ² + (e + κ y)²)`.
    fn integral_rate(&self, lookahead: f64, kappa: f64, y: f64) -> f64 {
        let e = self.cross_track;
        lookahead * e / (lookahead * lookahead + (e + kappa * y).powi(2))
    }
}

/// The orbit of signed radius `radius` about `centre`: on it the position is
/// `centre + R (cos ψ, sin ψ)`; the cross-track error is positive outside.
fn circle_guide(p: (f64, f64), centre: (f64, f64), radius: f64, speed: f64) -> Guide {
    let (rx, rz) = (p.0 - centre.0, p.1 - centre.1);
    let phi = rz.atan2(rx);
    let path = if radius > 0.0 { phi } else { phi - PI };
    Guide { path, sense: radius.signum(), rate: speed / radius, cross_track: rx.hypot(rz) - radius.abs() }
}

/// The leg from `from` to `to`: its guide, the distance along it and its length.
fn leg_guide(from: (f64, f64), to: (f64, f64), p: (f64, f64)) -> (Guide, f64, f64) {
    let (dx, dz) = (to.0 - from.0, to.1 - from.1);
    let length = dx.hypot(dz);
    // the heading ψ points along (−sin ψ, cos ψ); increasing ψ turns it away from
    // n̂ = (cos α, sin α)
    let alpha = (-dx).atan2(dz);
    let (tx, tz) = (dx / length, dz / length);
    let (nx, nz) = (alpha.cos(), alpha.sin());
    let (px, pz) = (p.0 - from.0, p.1 - from.1);
    let e = px * nx + pz * nz;
    (Guide { path: alpha, sense: 1.0, rate: 0.0, cross_track: e }, px * tx + pz * tz, length)
}

/// The closed loop over the plant `beat`: it integrates one beat (or its first
/// `span`) of length `h` at the beat's values from a state, showing every step to
/// `step`; its counts and the time it failed at, if it did.
fn closed_loop<const N: usize>(
    g: &GaitSpec,
    values: &[f64],
    plant: &Options,
    opts: &FollowOptions,
    d: Design,
    y0: State<N>,
    mut beat_of: impl FnMut(&[f64], &State<N>, (f64, f64), &mut dyn FnMut(&Step<N>)) -> (Counts, Option<f64>),
) -> Follow {
    let fi = g.index("f").expect("a common parameter");
    let slip = N == 8;
    let (lo, hi) = d.map.range();
    let task = &opts.task;
    let target = match task {
        // the start heads at 0: the target the shorter way round from there
        Task::Heading(h) => wrap(*h),
        Task::TurnRate(w) => *w,
        _ => 0.0,
    };
    let centre = match task {
        Task::Circle { radius, centre } => centre.unwrap_or((-radius, 0.0)),
        _ => (0.0, 0.0),
    };
    let points: Vec<(f64, f64)> = match task {
        Task::Waypoints(p) => std::iter::once((0.0, 0.0)).chain(p.iter().copied()).collect(),
        _ => Vec::new(),
    };
    let mut waypoints: Vec<Waypoint> =
        points.iter().skip(1).map(|&at| Waypoint { at, reached: None, missed: false }).collect();
    let mut leg = 0usize;
    let mut reference = Reference { psi: 0.0, rate: y0[4] };
    let mut vals = values.to_vec();
    let n_samples = (plant.duration / plant.sample * (1.0 + 1e-12)).floor() as usize + 1;
    let mut samples: Vec<Sample> = Vec::with_capacity(n_samples.min(1 << 20));
    let mut beats: Vec<Beat> = Vec::new();
    let mut counts = Counts::default();
    let (mut t, mut y) = (0.0f64, y0);
    let mut before: Option<(f64, State<N>, f64)> = None; // the last boundary: t, state, reference ψ
    let mut integral = 0.0;
    // the integral state of the line-of-sight guidance
    let mut guidance = 0.0;
    let mut blew_up = false;
    let mut infeasible: Option<String> = None;
    let (w_lo, w_hi) = d.map.rate_range();
    let (k_lo, k_hi) = d.map.curvature_range();
    let holding = d.speed_hold.is_some();
    let mut speed_integral = 0.0;
    let push_sample = |samples: &mut Vec<Sample>, ts: f64, s: &State<N>, beat: &Beat, cross: Option<f64>| {
        samples.push(Sample {
            t: ts,
            x: s[0],
            z: s[1],
            heading: s[2],
            v: s[3],
            omega1: s[4],
            u: slip.then(|| s[6]),
            command: beat.command,
            reference: beat.reference,
            frequency: holding.then_some(beat.frequency),
            cross_track: cross,
        });
    };
    while t < plant.duration * (1.0 - 1e-12) {
        let pos = (y[0], y[1]);
        let w_bar = match before {
            Some((tb, yb, _)) => (y[2] - yb[2]) / (t - tb),
            None => y[4],
        };
        // the heading the controller closes on: the last beat's mean, advanced by half
        // a beat at its mean rate (the head's wobble within a beat is the gait's)
        let psi = match (before, beats.last()) {
            (Some((tb, _, _)), Some(b)) => b.mean_heading + w_bar * (t - tb) / 2.0,
            _ => y[2],
        };
        // the speed loop first: it sets the next beat's length
        let (f_cmd, f_saturated) = match &d.speed_hold {
            None => (vals[fi], false),
            Some(sd) => {
                let v_bar = match before {
                    Some((tb, yb, _)) => (y[5] - yb[5]) / (t - tb),
                    None => y[3],
                };
                let e_v = sd.target - v_bar;
                let f_ff = if opts.feedforward { sd.frequency } else { values[fi] };
                let unsat = f_ff + (sd.kp * e_v + sd.ki * speed_integral) / sd.slope;
                let f = unsat.clamp(sd.limits.0, sd.limits.1);
                if !((unsat > sd.limits.1 && e_v > 0.0) || (unsat < sd.limits.0 && e_v < 0.0)) {
                    speed_integral += e_v / f;
                }
                (f, f != unsat)
            }
        };
        let h = 1.0 / f_cmd;
        // the reference now and over the next beat
        let (measured, reference_now, w_ref, ff_rate, ff_curvature) = match task {
            Task::Heading(_) | Task::TurnRate(_) => {
                let now = reference;
                let mut next = reference;
                next.advance(task, target, d.lambda, d.rate_limit, h);
                reference = next;
                let w_ref = match before {
                    Some((tb, _, psi_b)) => (now.psi - psi_b) / (t - tb),
                    None => now.rate,
                };
                let ff = (next.psi - now.psi) / h + d.yaw_time_constant * (next.rate - now.rate) / h;
                (psi, now.psi, w_ref, Some(ff), None)
            }
            Task::Circle { radius, .. } => {
                let speed = if slip { y[3].hypot(y[6]) } else { y[3] };
                let gd = circle_guide(pos, centre, *radius, speed.max(0.0));
                let desired = psi + wrap(gd.heading(d.lookahead, d.kappa, guidance) - psi);
                guidance += h * gd.integral_rate(d.lookahead, d.kappa, guidance);
                (psi, desired, gd.rate, None, Some(1.0 / radius))
            }
            Task::Waypoints(_) => {
                // switch legs: reached within the acceptance radius, or passed along the leg
                while leg + 1 < points.len() {
                    let to = points[leg + 1];
                    let (_, s, length) = leg_guide(points[leg], to, pos);
                    if (pos.0 - to.0).hypot(pos.1 - to.1) <= d.acceptance {
                        waypoints[leg].reached = Some(t);
                    } else if s > length {
                        waypoints[leg].missed = true;
                    } else {
                        break;
                    }
                    leg += 1;
                    guidance = 0.0;
                }
                if leg + 1 >= points.len() {
                    // the last waypoint: the run ends here
                    break;
                }
                let (gd, _, _) = leg_guide(points[leg], points[leg + 1], pos);
                let desired = psi + wrap(gd.heading(d.lookahead, d.kappa, guidance) - psi);
                guidance += h * gd.integral_rate(d.lookahead, d.kappa, guidance);
                (psi, desired, 0.0, Some(0.0), None)
            }
        };
        let error = reference_now - measured;
        // the feedforward
        let feedforward = |map: &TurnMap| match (opts.feedforward, ff_rate, ff_curvature) {
            (true, Some(w), _) => map.param_for_rate(w).0,
            (true, None, Some(k)) => map.param_for_curvature(k).0,
            _ => d.neutral,
        };
        // with the speed held, the maps of the beat's frequency (interpolated between
        // the two bracketing ones)
        let (p_ff, slope) = match &d.speed_hold {
            None => (feedforward(&d.map), d.slope),
            Some(sd) => {
                let (a, b, w) = sd.bracket(f_cmd);
                let k = |m: &TurnMap| m.slope_at(m.neutral().unwrap_or(d.neutral));
                ((1.0 - w) * feedforward(a) + w * feedforward(b), (1.0 - w) * k(a) + w * k(b))
            }
        };
        if infeasible.is_none() {
            infeasible = match task {
                Task::TurnRate(w) if *w < w_lo || *w > w_hi => Some(format!(
                    "the turn rate {w} rad/s is beyond the steady turn rates the gait makes within the limits, \
                     [{w_lo:.6}, {w_hi:.6}] rad/s"
                )),
                Task::Circle { radius, .. } if 1.0 / radius < k_lo || 1.0 / radius > k_hi => Some(format!(
                    "the radius {radius} m is tighter than the gait can turn within the limits (steady radii from \
                     {:.6} m)",
                    d.min_radius
                )),
                _ => None,
            };
        }
        if infeasible.is_none() {
            if let Some(sd) = d.speed_hold.as_ref().filter(|sd| sd.saturated) {
                let (a, b) = sd.map.range();
                infeasible = Some(format!(
                    "the speed {} m/s is beyond the straight speeds the gait makes within the frequency limits, \
                     [{a:.6}, {b:.6}] m/s",
                    sd.target
                ));
            }
        }
        let gn = d.gains;
        let correction = gn.kp * error + gn.ki * integral + gn.kd * (w_ref - w_bar);
        let unsat = p_ff + correction / slope;
        let command = unsat.clamp(lo, hi);
        let saturated = command != unsat;
        // anti-windup: no integration that would push the command further into its limit
        let push = gn.ki * error / slope;
        if !((unsat > hi && push > 0.0) || (unsat < lo && push < 0.0)) {
            integral += error * h;
        }
        let beat = Beat {
            t,
            heading: y[2],
            mean_heading: f64::NAN,
            frequency: f_cmd,
            frequency_saturated: f_saturated,
            mean_speed: f64::NAN,
            measured,
            reference: reference_now,
            error,
            feedforward: p_ff,
            command,
            saturated,
            leg,
        };
        beats.push(beat);
        before = Some((t, y, reference_now));
        vals[opts.actuate] = command;
        vals[fi] = f_cmd;
        let span = h.min(plant.duration - t);
        let start = t;
        let mut reached = y;
        let cross_of = |s: &State<N>| -> Option<f64> {
            match task {
                Task::Circle { radius, .. } => Some((s[0] - centre.0).hypot(s[1] - centre.1) - radius.abs()),
                Task::Waypoints(_) => Some(leg_guide(points[leg], points[leg + 1], (s[0], s[1])).0.cross_track),
                _ => None,
            }
        };
        // a sample on the boundary belongs to the beat that starts there
        let beat_end = start + span;
        let last_beat = beat_end >= plant.duration * (1.0 - 1e-12);
        if samples.len() < n_samples {
            let ts = samples.len() as f64 * plant.sample;
            if ts <= t * (1.0 + 1e-14) {
                push_sample(&mut samples, ts, &y, &beat, cross_of(&y));
            }
        }
        let mut heading_integral = 0.0;
        let (c, b) = beat_of(&vals, &y, (span, h), &mut |st: &Step<N>| {
            let end = start + st.t + st.h;
            while samples.len() < n_samples {
                let ts = samples.len() as f64 * plant.sample;
                if ts > end * (1.0 + 1e-14) || (!last_beat && ts >= beat_end * (1.0 - 1e-14)) {
                    break;
                }
                let s = st.at(ts - start);
                let cross = cross_of(&s);
                push_sample(&mut samples, ts, &s, &beat, cross);
            }
            reached = st.at(st.t + st.h);
            // ∫ψ dt over the step by 3-point Gauss–Legendre on the continuous extension
            let (c, r) = (st.t + 0.5 * st.h, 0.5 * st.h * (0.6f64).sqrt());
            heading_integral += st.h / 18.0 * (5.0 * st.at(c - r)[2] + 8.0 * st.at(c)[2] + 5.0 * st.at(c + r)[2]);
        });
        counts.steps += c.steps;
        counts.rejected += c.rejected;
        counts.evaluations += c.evaluations;
        let covered = b.unwrap_or(span);
        if let Some(last) = beats.last_mut() {
            last.mean_heading = if covered > 0.0 { heading_integral / covered } else { y[2] };
            last.mean_speed = if covered > 0.0 { (reached[5] - y[5]) / covered } else { y[3] };
        }
        if b.is_some() {
            blew_up = true;
            t = start + covered;
            break;
        }
        y = reached;
        t = start + span;
    }
    let summary = summarise(task, target, &beats, &samples, &waypoints, t, blew_up, infeasible, counts, opts);
    Follow { design: d, beats, samples, summary }
}

#[allow(clippy::too_many_arguments)]
fn summarise(
    task: &Task,
    target: f64,
    beats: &[Beat],
    samples: &[Sample],
    waypoints: &[Waypoint],
    duration: f64,
    blew_up: bool,
    infeasible: Option<String>,
    counts: Counts,
    opts: &FollowOptions,
) -> FollowSummary {
    let command_range =
        beats.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x.command), b.max(x.command)));
    let mut s = FollowSummary {
        task: task.name(),
        duration,
        beats: beats.len(),
        blew_up,
        saturated_beats: beats.iter().filter(|b| b.saturated).count(),
        command_range,
        infeasible,
        target: None,
        settling_time: None,
        settling_beats: None,
        overshoot: None,
        final_error: None,
        wobble: None,
        rms_error: None,
        max_error: None,
        rate_settling_time: None,
        mean_rate: None,
        rate_error: None,
        measured_radius: None,
        radius_error: None,
        rms_cross_track: None,
        max_cross_track: None,
        waypoints: waypoints.to_vec(),
        mean_speed: None,
        speed_error: None,
        speed_settling_time: None,
        frequency_range: None,
        frequency_saturated_beats: beats.iter().filter(|b| b.frequency_saturated).count(),
        counts,
    };
    if let Some(target) = opts.speed.map(|h| h.target) {
        let means: Vec<(f64, f64)> = beats
            .iter()
            .enumerate()
            .filter(|(_, b)| b.mean_speed.is_finite())
            .map(|(i, b)| (beats.get(i + 1).map_or(duration, |n| n.t), b.mean_speed))
            .collect();
        let k = means.len();
        if k >= 10 {
            let mean = means[k - 10..].iter().map(|m| m.1).sum::<f64>() / 10.0;
            s.mean_speed = Some(mean);
            s.speed_error = Some((mean - target) / target);
        }
        let last_out = means.iter().rposition(|&(_, m)| (m - target).abs() > 0.02 * target);
        s.speed_settling_time = match last_out {
            None => Some(0.0),
            Some(i) if i + 1 < k => Some(means[i].0),
            _ => None,
        };
        s.frequency_range = Some(
            beats.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x.frequency), b.max(x.frequency))),
        );
    }
    let rms_max = |xs: &[f64]| -> (Option<f64>, Option<f64>) {
        if xs.is_empty() {
            return (None, None);
        }
        let rms = (xs.iter().map(|x| x * x).sum::<f64>() / xs.len() as f64).sqrt();
        (Some(rms), Some(xs.iter().fold(0.0f64, |m, x| m.max(x.abs()))))
    };
    if matches!(task, Task::Heading(_) | Task::TurnRate(_)) {
        let errors: Vec<f64> = beats.iter().map(|b| b.error).collect();
        (s.rms_error, s.max_error) = rms_max(&errors);
    }
    match task {
        Task::Heading(_) => {
            // on the beats' mean headings: the head's wobble within a beat is the gait's
            s.target = Some(target);
            let means: Vec<(f64, f64)> = beats
                .iter()
                .enumerate()
                .filter(|(_, b)| b.mean_heading.is_finite())
                .map(|(i, b)| (beats.get(i + 1).map_or(duration, |n| n.t), b.mean_heading))
                .collect();
            let last_out = means.iter().rposition(|&(_, m)| (m - target).abs() > opts.band);
            let settled_from = match last_out {
                None => Some(0),
                Some(i) if i + 1 < means.len() => Some(i + 1),
                _ => None,
            };
            // the time by which the first beat inside the band ends
            s.settling_time = settled_from.map(|i| means[i].0);
            s.settling_beats = settled_from.map(|i| i + 1);
            let sense = target.signum();
            let beyond = means.iter().map(|&(_, m)| (m - target) * sense).fold(0.0f64, f64::max);
            s.overshoot = (target != 0.0).then(|| beyond / target.abs());
            s.final_error = means.last().map(|&(_, m)| target - m);
            // the wobble: the heading's peak-to-peak within the last whole beat
            if beats.len() >= 2 {
                let (a, b) = (beats[beats.len() - 2].t, beats[beats.len() - 1].t);
                let inside = samples.iter().filter(|p| p.t >= a && p.t <= b).map(|p| p.heading);
                let (lo, hi) = inside.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), x| (l.min(x), h.max(x)));
                s.wobble = (hi >= lo).then_some(hi - lo);
            }
        }
        Task::TurnRate(w) => {
            // beat means from the boundaries' headings
            let means: Vec<(f64, f64)> =
                beats.windows(2).map(|b| (b[1].t, (b[1].heading - b[0].heading) / (b[1].t - b[0].t))).collect();
            let last_out = means.iter().rposition(|&(_, m)| (m - w).abs() > 0.02 * w.abs());
            s.rate_settling_time = match last_out {
                None => means.first().map(|m| m.0),
                Some(i) if i + 1 < means.len() => Some(means[i].0),
                _ => None,
            };
            let k = beats.len();
            if k >= 11 {
                let (a, b) = (&beats[k - 11], &beats[k - 1]);
                let mean = (b.heading - a.heading) / (b.t - a.t);
                s.mean_rate = Some(mean);
                s.rate_error = (*w != 0.0).then(|| (mean - w) / w);
            }
        }
        Task::Circle { radius, .. } => {
            let half: Vec<&Sample> = samples.iter().filter(|p| p.t >= 0.5 * duration).collect();
            let xs: Vec<f64> = half.iter().map(|p| p.x).collect();
            let zs: Vec<f64> = half.iter().map(|p| p.z).collect();
            if xs.len() >= 3 {
                if let Some([_, _, r]) = crate::track::taubin(&xs, &zs) {
                    s.measured_radius = Some(r);
                    s.radius_error = Some((r - radius.abs()) / radius.abs());
                }
            }
            let cross: Vec<f64> = half.iter().filter_map(|p| p.cross_track).collect();
            (s.rms_cross_track, s.max_cross_track) = rms_max(&cross);
        }
        Task::Waypoints(_) => {
            let cross: Vec<f64> = samples.iter().filter_map(|p| p.cross_track).collect();
            (s.rms_cross_track, s.max_cross_track) = rms_max(&cross);
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_designed_gains_place_the_three_poles_at_minus_lambda() {
        let (g, lambda) = design_gains(2.8, 0.5);
        let t = 2.8;
        // T s^3 + (1 + kd) s^2 + kp s + ki at s = -lambda and its first two derivatives vanish
        let p = |s: f64| t * s.powi(3) + (1.0 + g.kd) * s * s + g.kp * s + g.ki;
        let dp = |s: f64| 3.0 * t * s * s + 2.0 * (1.0 + g.kd) * s + g.kp;
        let ddp = |s: f64| 6.0 * t * s + 2.0 * (1.0 + g.kd);
        let s = -lambda;
        assert!(p(s).abs() < 1e-12 && dp(s).abs() < 1e-12 && ddp(s).abs() < 1e-12);
        assert!((lambda - TAU / 0.5 / 20.0).abs() < 1e-15);
        // a fast yaw response needs no rate damping: two poles at -lambda, the third faster
        let t = 0.05;
        let (g, lambda) = design_gains(t, 0.5);
        assert_eq!(g.kd, 0.0);
        let p = |s: f64| t * s.powi(3) + s * s + g.kp * s + g.ki;
        let dp = |s: f64| 3.0 * t * s * s + 2.0 * s + g.kp;
        let third = -(1.0 / t - 2.0 * lambda);
        assert!(p(-lambda).abs() < 1e-12 && dp(-lambda).abs() < 1e-12 && p(third).abs() < 1e-9);
        assert!(third < -lambda);
    }

    #[test]
    fn wrap_takes_angles_into_minus_pi_to_pi() {
        for (a, w) in [(0.0, 0.0), (3.0 * PI / 2.0, -PI / 2.0), (-3.0 * PI / 2.0, PI / 2.0), (PI, PI), (-PI, PI)] {
            assert!((wrap(a) - w).abs() < 1e-12, "{a}");
        }
    }

    #[test]
    fn line_of_sight_points_back_to_the_leg() {
        // a leg along +z (heading 0); a fish to the right (+x) must turn to
        // positive heading (towards -x)
        let (gd, s, length) = leg_guide((0.0, 0.0), (0.0, 2.0), (0.1, 0.5));
        assert!((gd.cross_track - 0.1).abs() < 1e-12 && (s - 0.5).abs() < 1e-12 && length == 2.0);
        assert!((gd.heading(0.2, 0.0, 0.0) - (0.5f64).atan()).abs() < 1e-12);
        // the integral state grows with the error and adds to it
        assert!(gd.integral_rate(0.2, 0.01, 0.0) > 0.0 && gd.heading(0.2, 0.01, 1.0) > gd.heading(0.2, 0.0, 0.0));
        // on an orbit of R > 0 about (-R, 0) from the origin heading 0, the path's direction is 0
        let gd = circle_guide((0.0, 0.0), (-0.3, 0.0), 0.3, 0.06);
        assert!(gd.heading(0.2, 0.0, 0.0).abs() < 1e-12 && gd.cross_track.abs() < 1e-12);
        assert!((gd.rate - 0.2).abs() < 1e-12);
        let gd = circle_guide((0.0, 0.0), (0.3, 0.0), -0.3, 0.06);
        assert!(wrap(gd.heading(0.2, 0.0, 0.0)).abs() < 1e-12 && gd.cross_track.abs() < 1e-12);
        // outside an R < 0 orbit: turn towards negative heading
        let gd = circle_guide((-0.05, 0.0), (0.3, 0.0), -0.3, 0.06);
        assert!(wrap(gd.heading(0.2, 0.0, 0.0)) < 0.0);
    }
}
