use fishturn::planar::{Balance, Common, TailAverages};
use fishturn_solver::planar::{balance3, solve3_scaled_in};
fn main() {
    let ex2 = std::env::args().nth(1).is_some();
    let (surge, yaw, sway, common, body) = if !ex2 {
        (
            [
                0.1457565210852966,
                0.0,
                0.009964422010229871,
                0.0,
                0.0,
                -0.22504191796705553,
                0.0,
                0.10738029596860617,
                0.0,
                0.726462677109452,
            ],
            [0.0, -0.16843202865683538, 0.0, 0.0, -0.012400079434672412, 0.0, 0.0, 0.0, -0.018716421097492084, 0.0],
            [0.0, 0.0, 0.0, 0.0, -0.13098748294801615, 0.0, 0.0, 0.0, -0.5738639428986214, 0.0],
            Common {
                b: 0.023236994880135708,
                rho: 1008.8464836527858,
                cd: 0.053498109145157915,
                s: 0.027714372825054182,
                gamma: 0.0013582837464011512,
            },
            fishturn::body::Body {
                mass: 0.3103022686956384,
                inertia: 1e-4,
                m_x: 0.38173339048934557,
                m_z: 0.01913677611216414,
                j_a: 1e-5,
                s_lat: 0.016073275840941256,
                c_lat: 1.482719766991822,
                c_l: 0.054449080943954946,
                c_m: 3.2927415802643495e-05,
            },
        )
    } else {
        (
            [
                0.0010847031664024797,
                0.0,
                0.006721478667921652,
                -0.003771948704629158,
                0.0,
                -0.15390800944829874,
                0.0,
                0.1555170152972169,
                0.0,
                1.200149773786628,
            ],
            [
                0.0,
                -0.01516215672456487,
                0.0,
                0.0,
                -0.03455634798272689,
                0.0,
                -0.00302627161470247,
                0.0,
                -0.22425256260248602,
                0.0,
            ],
            [
                0.0,
                -0.0037826105578038583,
                0.0,
                0.0,
                -0.23045274993357778,
                0.0,
                -0.019319657917086994,
                0.0,
                -2.5565047510441836,
                0.0,
            ],
            Common {
                b: 0.008137860505815626,
                rho: 1003.4123471065387,
                cd: 0.009400072935441942,
                s: 0.025272848455128366,
                gamma: 0.0018929317868621768,
            },
            fishturn::body::Body {
                mass: 0.09837569213452063,
                inertia: 1e-4,
                m_x: 0.37061997270791036,
                m_z: 0.005089681278599636,
                j_a: 1e-5,
                s_lat: 0.004664155539815274,
                c_lat: 1.0915047023431148,
                c_l: 0.04504198159002778,
                c_m: 0.0,
            },
        )
    };
    let bal = Balance { tail: TailAverages { surge, yaw, sway, added_mass: [[0.0; 3]; 3] }, common, body };
    let scaling = balance3(&bal.system([1.0; 3]));
    for mask in 0..8 {
        let s = [0, 1, 2].map(|k| if mask >> k & 1 == 1 { -1.0 } else { 1.0 });
        let region = s.map(|x| if x < 0.0 { -1i8 } else { 1 });
        let sol = solve3_scaled_in(&bal.system(s), region, scaling).unwrap();
        println!("orthant {s:?}: {:?} {:?}", sol.certificate, sol.verdict);
        for r in &sol.roots {
            println!("   {:?} res {:?} cond {:.2e} mult {}", r.point(), r.residual, r.conditioning, r.multiple);
        }
    }
    for s in [[1.0, 1.0, 1.0], [1.0, 1.0, -1.0]] {
        let sol = fishturn_solver::planar::solve3(&bal.system(s)).unwrap();
        println!("whole space with signs {s:?}: {:?}", sol.certificate);
        for r in &sol.roots {
            println!("   {:?} res {:?} cond {:.2e} mult {}", r.point(), r.residual, r.conditioning, r.multiple);
        }
    }
    let rep = fishturn::planar::steady_turns(&bal, 0.0, None).unwrap();
    for t in &rep.roots {
        println!("{} {} {:?}", t.omega1, t.v, t.planar.map(|p| p.u));
    }
}
#[allow(dead_code)]
fn whole() {}
