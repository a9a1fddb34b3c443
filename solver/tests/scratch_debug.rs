mod common;
use common::exact3::{self, CLASSES};
use fishturn_solver::planar::{describe3, solve3};

#[test]
#[ignore]
fn one() {
    let name = std::env::var("CLASS").unwrap();
    let class = *CLASSES.iter().find(|c| c.name() == name).unwrap();
    let seed: u64 = std::env::var("SEED").unwrap().parse().unwrap();
    let case = exact3::case(class, seed);
    println!("eqs {:?}", case.eqs);
    for w in case.simple.iter() {
        println!("simple {:?} cond {:e}", w, describe3(&case.eqs, *w).conditioning);
    }
    for w in case.double.iter() {
        println!("double {:?} cond {:e}", w, describe3(&case.eqs, *w).conditioning);
    }
    let sol = solve3(&case.eqs).unwrap();
    println!("certificate {:?} verdict {:?}", sol.certificate, sol.verdict);
    for r in &sol.roots {
        println!("found {:?} cond {:e} mult {}", r.point(), r.conditioning, r.multiple);
    }
    println!("check {:?}", exact3::check(&case, &sol));
}

#[test]
#[ignore]
fn many() {
    let name = std::env::var("CLASS").unwrap();
    let class = *CLASSES.iter().find(|c| c.name() == name).unwrap();
    let n: u64 = std::env::var("N").unwrap().parse().unwrap();
    let mut how = [0usize; 7];
    let mut hash = 0u64;
    let t = std::time::Instant::now();
    for seed in (1u64 << 32)..(1u64 << 32) + n {
        let case = exact3::case(class, seed);
        let sol = solve3(&case.eqs).unwrap();
        how[sol.certificate as usize] += 1;
        if sol.certified() {
            if let Err(e) = exact3::check(&case, &sol) {
                println!("WRONG {seed} {e}");
            }
        }
        let mut h = std::collections::hash_map::DefaultHasher::new();
        use std::hash::{Hash, Hasher};
        for r in &sol.roots {
            r.x.to_bits().hash(&mut h);
            r.y.to_bits().hash(&mut h);
            r.z.to_bits().hash(&mut h);
            r.multiple.hash(&mut h);
        }
        (sol.certificate as u8).hash(&mut h);
        hash = hash.wrapping_add(h.finish());
        if std::env::var_os("PER").is_some() {
            println!("CASE {seed} {:?} {:x}", sol.certificate, h.finish());
        }
    }
    println!("{} {how:?} hash {hash:x} {:.3} ms/case", name, t.elapsed().as_secs_f64() * 1e3 / n as f64);
}
