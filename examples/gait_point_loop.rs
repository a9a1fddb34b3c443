//! A loop of gait points for instruction counts, which do not drift with the
//! machine's speed as criterion's times do (docs/performance.md):
//!
//! ```sh
//! cargo build --release --no-default-features --example gait_point_loop
//! valgrind --tool=callgrind --callgrind-out-file=/dev/null \
//!     target/release/examples/gait_point_loop planar 1000
//! ```
//!
//! `paper` or `planar`, and the number of `Model::turns` calls on the rigid tail at
//! the tan2010-sim preset. Divide callgrind's total by the count (the program's
//! start, about 0.25 M instructions, included), or take the difference of two
//! counts for the cost of one point alone.

use std::process::ExitCode;

use fishturn::{gait, Model};

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let g = gait::find("rigid").expect("the rigid gait is built in");
    let (model, n) = match args.as_slice() {
        [body, n] => match (body.as_str(), n.parse::<usize>()) {
            ("paper", Ok(n)) => (Model::paper(g), n),
            ("planar", Ok(n)) => (Model::planar(g), n),
            _ => return usage(),
        },
        _ => return usage(),
    };
    let values = model.point("tan2010-sim", None).expect("the tan2010-sim preset is built in");
    let mut roots = 0;
    for _ in 0..n {
        match model.turns(std::hint::black_box(&values)) {
            Ok(report) => roots += std::hint::black_box(report).roots.len(),
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::FAILURE;
            }
        }
    }
    println!("{n} gait points, {roots} roots in all");
    ExitCode::SUCCESS
}

fn usage() -> ExitCode {
    eprintln!("usage: gait_point_loop paper|planar COUNT (COUNT a whole number)");
    ExitCode::from(2)
}
