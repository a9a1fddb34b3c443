//! What the benches share: the two end-to-end sweeps of issue 14's output target.

use fishturn::gait::{self, GaitSpec};
use fishturn::sweep::{self, Vary};

/// Counts the rows of a sweep.
pub struct Count<'a>(pub &'a mut usize);

impl sweep::Observer for Count<'_> {
    fn row(&mut self, _: &sweep::Row) -> std::io::Result<()> {
        *self.0 += 1;
        Ok(())
    }
}

/// As the CLI: rows kept, formatted in the pool after every chunk, written to a sink.
struct Csv {
    rows: sweep::CsvRows,
    out: std::io::BufWriter<std::io::Sink>,
}

impl sweep::Observer for Csv {
    fn row(&mut self, r: &sweep::Row) -> std::io::Result<()> {
        self.rows.push(r);
        Ok(())
    }
    fn progress(&mut self, _done: u64) -> std::io::Result<()> {
        self.rows.flush(&mut self.out)
    }
}

/// The sweep of 10^6 rigid points over θb ∈ [0, 0.7) at tan2010-sim.
pub struct Million {
    gait: &'static GaitSpec,
    base: Vec<f64>,
    vary: Vec<Vary>,
}

impl Million {
    pub fn new() -> Million {
        let gait = gait::find("rigid").expect("built-in gait");
        let base = gait.preset("tan2010-sim").expect("built-in preset");
        let n = 1_000_000;
        let vary = vec![Vary {
            key: "theta_b".into(),
            index: gait.index("theta_b").expect("rigid has theta_b"),
            start: 0.0,
            step: 0.7 / n as f64,
            count: n,
            values: None,
        }];
        Million { gait, base, vary }
    }

    /// The sweep without output (rows counted), in the current rayon pool.
    pub fn no_output(&self) -> usize {
        let mut k = 0;
        sweep::run(&fishturn::Model::paper(self.gait), &self.base, &self.vary, &mut Count(&mut k)).expect("sweep");
        k
    }

    /// The sweep with the CLI's CSV output into a sink, in the current rayon pool.
    pub fn csv(&self) {
        let mut w = Csv { rows: Default::default(), out: std::io::BufWriter::new(std::io::sink()) };
        sweep::run(&fishturn::Model::paper(self.gait), &self.base, &self.vary, &mut w)
            .and_then(|()| w.rows.flush(&mut w.out))
            .expect("sweep");
    }
}
