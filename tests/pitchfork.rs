//! Certified means right near a pitchfork of straight swimming: a mirror pair of
//! turning roots close to the straight one. The two lists once certified wrongly
//! (a merge of distinct roots; straight swimming lost), the paper's two-unknown
//! solver on the same structure, and a census of constructed pitchforks with exact
//! roots through the fish's steady turns (`planar::steady_turns`).

#[path = "../solver/tests/common/exact3.rs"]
mod exact3;

use assert_cmd::Command;
use fishturn::planar::{self, Balance, Common, TailAverages};
use fishturn::turns::Turn;

fn solve_json(args: &[&str]) -> serde_json::Value {
    let out = Command::cargo_bin("fishturn").unwrap().args(["solve", "--json"]).args(args).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

fn point(r: &serde_json::Value) -> [f64; 3] {
    ["omega1", "v", "u"].map(|k| r[k].as_f64().unwrap_or(0.0))
}

/// The mirror pair 5.6e-11 of its size from straight swimming: three roots, none
/// merged (once one, certified `bezout`): the straight root exact, the pair to the
/// reference's eight digits.
#[test]
fn three_roots_ten_orders_apart_stay_three() {
    let v = solve_json(&[
        "--body", "planar", "--preset", "tan2010-sim",
        "--F=0.1457565210852966,0.0,0.009964422010229871,0.0,0.0,-0.22504191796705553,0.0,0.10738029596860617,0.0,0.726462677109452",
        "--G=0.0,-0.16843202865683538,0.0,0.0,-0.012400079434672412,0.0,0.0,0.0,-0.018716421097492084,0.0",
        "--L=0.0,0.0,0.0,0.0,-0.13098748294801615,0.0,0.0,0.0,-0.5738639428986214,0.0",
        "--set", "b=0.023236994880135708", "--set", "Cd=0.053498109145157915", "--set", "rho=1008.8464836527858",
        "--set", "S=0.027714372825054182", "--set", "gamma=0.0013582837464011512", "--set", "M=0.3103022686956384",
        "--set", "m_x=0.38173339048934557", "--set", "m_z=0.01913677611216414", "--set", "S_lat=0.016073275840941256",
        "--set", "C_lat=1.482719766991822", "--set", "C_L=0.054449080943954946", "--set", "C_M=3.2927415802643495e-05",
    ]);
    let mut roots: Vec<[f64; 3]> = v["roots"].as_array().unwrap().iter().map(point).collect();
    roots.sort_by(|a, b| a[0].total_cmp(&b[0]));
    assert_eq!(roots.len(), 3, "{v}");
    let v0 = 0.19791160466983876;
    assert_eq!(roots[1], [0.0, v0, 0.0]);
    for (r, s) in [(roots[0], -1.0), (roots[2], 1.0)] {
        assert!((r[0] - s * 5.6441509e-11).abs() <= 1e-7 * 5.6441509e-11, "{r:?}");
        assert!((r[2] - s * 3.0152402e-11).abs() <= 1e-7 * 3.0152402e-11, "{r:?}");
        assert!((r[1] - v0).abs() <= 1e-15 * v0);
    }
}

/// Straight swimming, a simple but ill-conditioned root (singular value 5e-10),
/// is found on its own (once "no real steady state", certified
/// `extended_precision`).
#[test]
fn straight_swimming_is_never_lost() {
    let v = solve_json(&[
        "--body", "planar", "--preset", "tan2010-sim",
        "--F=0.0010847031664024797,0.0,0.006721478667921652,-0.003771948704629158,0.0,-0.15390800944829874,0.0,0.1555170152972169,0.0,1.200149773786628",
        "--G=0.0,-0.01516215672456487,0.0,0.0,-0.03455634798272689,0.0,-0.00302627161470247,0.0,-0.22425256260248602,0.0",
        "--L=0.0,-0.0037826105578038583,0.0,0.0,-0.23045274993357778,0.0,-0.019319657917086994,0.0,-2.5565047510441836,0.0",
        "--set", "b=0.008137860505815626", "--set", "Cd=0.009400072935441942", "--set", "rho=1003.4123471065387",
        "--set", "S=0.025272848455128366", "--set", "gamma=0.0018929317868621768", "--set", "M=0.09837569213452063",
        "--set", "m_x=0.37061997270791036", "--set", "m_z=0.005089681278599636", "--set", "S_lat=0.004664155539815274",
        "--set", "C_lat=1.0915047023431148", "--set", "C_L=0.04504198159002778", "--set", "C_M=0.0",
    ]);
    let roots: Vec<[f64; 3]> = v["roots"].as_array().unwrap().iter().map(point).collect();
    assert!(roots.contains(&[0.0, 0.014763091703016403, 0.0]), "{v}");
}

/// The paper's body near a pitchfork: the moment `ω1·(A1 + A4 v)` (zero bias) and
/// a force even in ω1, straight swimming at `v0 = 0.1` and the pair at `v1 =
/// −A1/A4` ever closer to it: every root listed, certified, the pair's ω1 to ten
/// digits of `√(−F(0, v1)/a2)` computed exactly.
#[test]
fn the_paper_solver_finds_the_pair_however_close() {
    for a1 in [-0.10001f64, -0.1000001, -0.10000000001, -0.100000000000001] {
        let a = "0.05,0,1,-0.4,0,-1";
        let big_a = format!("0,{a1},0,0,1,0");
        let v = solve_json(&["--a", a, "--A", &big_a]);
        assert_eq!(v["certified"], true, "A1 = {a1}: {v}");
        let roots = v["roots"].as_array().unwrap();
        assert_eq!(roots.len(), 4, "A1 = {a1}: {v}");
        // the force on the line v = v1: −(v − 0.1)(v + 0.5) + ω²; exactly, with v1 = −A1
        let v1 = -a1;
        let w = ((v1 - 0.1) * (v1 + 0.5)).sqrt();
        let pair: Vec<f64> = roots.iter().map(|r| r["omega1"].as_f64().unwrap()).filter(|w| *w != 0.0).collect();
        assert_eq!(pair.len(), 2);
        for p in pair {
            // (the coefficients 0.05, 0.4 and A1 are not exact in binary: ω1 to the
            // relative error their rounding leaves, ~1e-16 over (v1 − v0))
            let allowed = 1e-9_f64.max(4e-16 / (v1 - 0.1));
            assert!((p.abs() - w).abs() <= allowed * w, "A1 = {a1}: {p} vs {w}");
        }
    }
}

/// A constructed case of three quadrics as the planar body's balances: the tail's
/// averages are the equations (the one even in `(x, z)` the surge), the body adds
/// nothing (no mass, drag or lateral force), so that the fish's steady turns are
/// exactly the case's solutions.
fn as_balance(case: &exact3::Case) -> Balance {
    let [odd_a, even, odd_b] = case.eqs.map(|q| q.0);
    Balance {
        tail: TailAverages { surge: even, yaw: odd_a, sway: odd_b, added_mass: [[0.0; 3]; 3] },
        common: Common { b: 0.02, rho: 1000.0, cd: 0.0, s: 0.0, gamma: 0.0 },
        body: fishturn::body::Body {
            mass: 0.0,
            inertia: 1e-4,
            m_x: 0.0,
            m_z: 0.0,
            j_a: 0.0,
            s_lat: 0.0,
            c_lat: 0.0,
            c_l: 0.0,
            c_m: 0.0,
        },
    }
}

/// Whether the turns are exactly the case's solutions: each within the error a
/// backward-stable answer allows (or 1e-12 of the case's size for one on the line
/// of straight swimming, found in closed form), once, and nothing else.
fn exact(case: &exact3::Case, turns: &[Turn]) -> Result<(), String> {
    let found: Vec<[f64; 3]> = turns.iter().map(|t| [t.omega1, t.v, t.planar.map_or(0.0, |p| p.u)]).collect();
    let size = case.simple.iter().flatten().fold(f64::MIN_POSITIVE, |m, x| m.max(x.abs()));
    let mut used = vec![false; found.len()];
    for w in &case.simple {
        let tol = exact3::stable_error(case, *w, 1e-16);
        let on_line = w[0] == 0.0 && w[2] == 0.0;
        let within = |i: usize| {
            (0..3).all(|k| {
                let allowed = if on_line { tol[k].max(1e-12 * size) } else { tol[k] };
                (found[i][k] - w[k]).abs() <= allowed.max(1e-200 * size)
            })
        };
        // the nearest free one (close roots both claim the two found near them)
        let dist = |i: usize| (0..3).map(|k| (found[i][k] - w[k]).abs()).fold(0.0, f64::max);
        let hit = (0..found.len()).filter(|&i| !used[i] && within(i)).min_by(|&a, &b| dist(a).total_cmp(&dist(b)));
        match hit {
            Some(i) => used[i] = true,
            None => return Err(format!("missing {w:?} (found {found:?})")),
        }
    }
    match used.iter().position(|u| !u) {
        Some(i) => Err(format!("extra {:?}", found[i])),
        None => Ok(()),
    }
}

/// Below this conditioning (the determinant of the unit gradients) a solution is
/// numerically singular: within a hundred roundings of a double one (as in the
/// solver's census).
const SINGULAR: f64 = 1e-14;

/// The census of the pitchfork class through the fish's steady turns: the straight
/// solutions found on their own, the pair refined apart. Returns the uncertified
/// cases: all, those without a numerically singular solution, and those that
/// report a cluster with its count. None is wrong; a certified list has no cluster
/// (the class has no double solution).
fn census(first: u64, n: u64) -> (usize, usize, usize) {
    let (mut uncertified, mut regular, mut clustered, mut wrong) = (0, 0, 0, Vec::new());
    for seed in first..first + n {
        let case = exact3::case(exact3::Class::Pitchfork, seed);
        let balance = as_balance(&case);
        assert!(balance.admits_straight());
        let report = planar::steady_turns(&balance, 0.0, None).unwrap();
        let clusters: Vec<usize> = report.roots.iter().filter_map(|t| t.cluster).collect();
        assert!(clusters.iter().all(|&c| c >= 2), "seed {seed}: cluster counts {clusters:?}");
        if report.certified && !clusters.is_empty() {
            wrong.push((seed, format!("certified with a cluster {clusters:?}")));
        }
        clustered += usize::from(!clusters.is_empty());
        if !report.certified {
            uncertified += 1;
            let worst = case
                .simple
                .iter()
                .map(|w| fishturn_solver::planar::describe3(&case.eqs, *w).conditioning)
                .fold(f64::INFINITY, f64::min);
            regular += usize::from(worst >= SINGULAR);
        } else if let Err(e) = exact(&case, &report.roots) {
            wrong.push((seed, e));
        }
    }
    println!(
        "pitchfork through the steady turns: {n} cases from {first}, {uncertified} uncertified ({regular} without a \
         numerically singular solution, {clustered} with a cluster), {} wrong",
        wrong.len()
    );
    assert!(wrong.is_empty(), "{} of {n} certified wrongly, first {:?}", wrong.len(), &wrong[..wrong.len().min(3)]);
    (uncertified, regular, clustered)
}

#[test]
fn constructed_pitchforks_are_never_certified_wrongly() {
    let (_, regular, clustered) = census(1 << 32, 300);
    // (the clusters double precision does not separate are reported with their count)
    assert!(clustered > 0, "no cluster reported in 300 pitchforks");
    // the share of clusters not separated that are not numerically singular, held to
    // what was measured (docs/solver.md) with a margin
    assert!(regular as f64 <= 0.15 * 300.0, "{regular} of 300 uncertified without a numerically singular solution");
}

#[test]
#[ignore = "exhaustive tier: 2*10^4 constructed pitchforks through the steady turns (PITCHFORK_CASES)"]
fn many_constructed_pitchforks() {
    let n = std::env::var("PITCHFORK_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(20_000);
    census(1 << 33, n);
}

/// A double root (the balance curves tangent) is listed once with its count, in a
/// certified list; the table says so.
#[test]
fn a_double_root_is_listed_with_its_count() {
    // v = ω1² and v = 0: tangent at the origin
    let v = solve_json(&["--a", "0,0,-1,1,0,0", "--A", "0,0,0,1,0,0"]);
    assert_eq!(v["certified"], true, "{v}");
    let roots = v["roots"].as_array().unwrap();
    assert_eq!(roots.len(), 1, "{v}");
    assert_eq!(roots[0]["cluster"], 2, "{v}");
    let out = Command::cargo_bin("fishturn")
        .unwrap()
        .args(["solve", "--a", "0,0,-1,1,0,0", "--A", "0,0,0,1,0,0"])
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&out.stdout).contains("is a double root"));
    // a simple root has none
    let v = solve_json(&["--a", "0,0,-1,1,0,0", "--A", "-1,0,0,1,0,0"]);
    assert!(v["roots"].as_array().unwrap().iter().all(|r| r["cluster"].is_null()), "{v}");
}

/// Through the pitchfork along a family of gait-like balances (the first example's,
/// the moment's coefficient of ω1 scaled by `1 + x`, `x = ±10⁻ᵏ`, k = 3 … 16): every
/// list certified, straight swimming in it exactly, the turning roots near it a
/// mirror pair `(±ω1, v, ±u)` where the pair exists and none where it does
/// not — and the pair's `|ω1|` linear in `x` across the bifurcation, `c·(x − x*)`
/// with `c` and `x*` from two members (`x = −10⁻⁴` and `−10⁻¹⁶`), to 1 % at every
/// other member: what the double-precision lists once merged (at `|x − x*|` below
/// 1e-9) follows the line through the far ones.
#[test]
fn the_pair_is_born_from_straight_swimming_certified_all_the_way() {
    let f = "--F=0.1457565210852966,0.0,0.009964422010229871,0.0,0.0,-0.22504191796705553,0.0,0.10738029596860617,0.0,0.726462677109452";
    let l = "--L=0.0,0.0,0.0,0.0,-0.13098748294801615,0.0,0.0,0.0,-0.5738639428986214,0.0";
    let sets = [
        "b=0.023236994880135708",
        "Cd=0.053498109145157915",
        "rho=1008.8464836527858",
        "S=0.027714372825054182",
        "gamma=0.0013582837464011512",
        "M=0.3103022686956384",
        "m_x=0.38173339048934557",
        "m_z=0.01913677611216414",
        "S_lat=0.016073275840941256",
        "C_lat=1.482719766991822",
        "C_L=0.054449080943954946",
        "C_M=3.2927415802643495e-05",
    ];
    let g1 = -0.16843202865683538f64;
    // x → |ω1| of the pair near straight swimming (None: no pair)
    let mut members: Vec<(f64, Option<f64>)> = Vec::new();
    for k in 3..=16 {
        for x in [10f64.powi(-k), -(10f64.powi(-k))] {
            let g = format!(
                "--G=0.0,{},0.0,0.0,-0.012400079434672412,0.0,0.0,0.0,-0.018716421097492084,0.0",
                g1 * (1.0 + x)
            );
            let mut args = vec!["--body", "planar", "--preset", "tan2010-sim", f, g.as_str(), l];
            for s in &sets {
                args.extend(["--set", s]);
            }
            let v = solve_json(&args);
            assert_eq!(v["certified"], true, "x = {x:e}: {v}");
            let roots: Vec<[f64; 3]> = v["roots"].as_array().unwrap().iter().map(point).collect();
            let straight: Vec<&[f64; 3]> = roots.iter().filter(|r| r[0] == 0.0 && r[2] == 0.0).collect();
            assert_eq!(straight.len(), 1, "x = {x:e}: {v}");
            let near: Vec<&[f64; 3]> = roots.iter().filter(|r| r[0] != 0.0 && r[0].abs() < 0.1).collect();
            let pair = match near.as_slice() {
                [] => None,
                [a, b] => {
                    // (each from its own orthant's solve: mirrored to the pair's conditioning)
                    let mirrored = (a[0] + b[0]).abs() <= 1e-9 * a[0].abs()
                        && (a[2] + b[2]).abs() <= 1e-9 * a[2].abs()
                        && (a[1] - b[1]).abs() <= 1e-12 * a[1].abs();
                    assert!(mirrored, "x = {x:e}: not a mirror pair: {v}");
                    assert!((a[1] - straight[0][1]).abs() < 1e-3, "x = {x:e}: {v}");
                    Some(a[0].abs())
                }
                _ => panic!("x = {x:e}: {} turning roots near straight swimming: {v}", near.len()),
            };
            members.push((x, pair));
        }
    }
    let at = |x: f64| members.iter().find(|m| m.0 == x).and_then(|m| m.1).expect("a pair there");
    let (x1, x2) = (-1e-4, -1e-16);
    let c = (at(x1) - at(x2)) / (x1 - x2);
    let x_star = x2 - at(x2) / c;
    assert!(x_star != 0.0 && x_star.abs() < 1e-6, "the bifurcation at x* = {x_star:e}");
    for &(x, pair) in &members {
        let predicted = c * (x - x_star);
        if (x - x_star).abs() < 0.1 * x_star.abs() {
            continue;
        }
        match pair {
            Some(w) => assert!(
                predicted > 0.0 && (w - predicted).abs() <= 0.01 * predicted,
                "x = {x:e}: |ω1| = {w:e}, the line {predicted:e}"
            ),
            None => assert!(predicted < 0.0, "x = {x:e}: no pair, the line {predicted:e}"),
        }
    }
}
