use fishturn::{
    gait,
    sweep::{self, Vary},
};
use std::io::Write;
struct Count(usize);
impl sweep::Observer for Count {
    fn row(&mut self, _: &sweep::Row) -> std::io::Result<()> {
        self.0 += 1;
        Ok(())
    }
}
struct Csv {
    w: sweep::CsvWriter,
    line: String,
    out: std::io::BufWriter<std::io::Sink>,
}
impl sweep::Observer for Csv {
    fn row(&mut self, r: &sweep::Row) -> std::io::Result<()> {
        self.line.clear();
        self.w.push(&mut self.line, r);
        self.line.push('\n');
        self.out.write_all(self.line.as_bytes())
    }
}
fn main() {
    let g = gait::find("rigid").unwrap();
    let base = g.preset("tan2010-sim").unwrap();
    let n: usize = std::env::args().nth(1).map_or(1_000_000, |s| s.parse().unwrap());
    let threads: usize = std::env::args().nth(2).map_or(1, |s| s.parse().unwrap());
    let vary = vec![Vary {
        key: "theta_b".into(),
        index: g.index("theta_b").unwrap(),
        start: 0.0,
        step: 0.7 / n as f64,
        count: n,
        values: None,
    }];
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    for _ in 0..3 {
        let t = std::time::Instant::now();
        let mut c = Count(0);
        pool.install(|| sweep::run(g, &base, &vary, &mut c)).unwrap();
        let a = t.elapsed().as_secs_f64();
        let t = std::time::Instant::now();
        let mut w = Csv { w: Default::default(), line: String::new(), out: std::io::BufWriter::new(std::io::sink()) };
        pool.install(|| sweep::run(g, &base, &vary, &mut w)).unwrap();
        let b = t.elapsed().as_secs_f64();
        println!("{threads} threads: no output {a:.3} s, csv {b:.3} s, ratio {:.3}", b / a);
    }
}
