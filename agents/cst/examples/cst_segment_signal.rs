//! Segments a 1-D signal read from a file (one `t,y` pair per line) with the CST segmenter
//! (one model: a line in t, γ = 0), for `scripts/cst_vs_ruptures.sh`. Prints the changepoints,
//! the segments' models and the time per run (segmentation only, best of the repeats).
//!
//!     cst_segment_signal FILE [--repeat R] [--expected-length K] [--noise-var S2]
//!                             [--particles N,M]

use std::time::Instant;

use skillbus_cst::{Model, NoisePrior, SegmentBasis, Segmenter, SegmenterConfig};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let path = args
        .next()
        .ok_or("usage: cst_segment_signal FILE [options]")?;
    let (mut repeat, mut k, mut s2, mut n, mut m) = (5usize, 500.0f64, 1.0f64, 100usize, 50usize);
    while let Some(flag) = args.next() {
        let value = args.next().ok_or(format!("{flag} needs a value"))?;
        match flag.as_str() {
            "--repeat" => repeat = value.parse()?,
            "--expected-length" => k = value.parse()?,
            "--noise-var" => s2 = value.parse()?,
            "--particles" => {
                let (a, b) = value.split_once(',').ok_or("--particles N,M")?;
                (n, m) = (a.parse()?, b.parse()?);
            }
            _ => return Err(format!("unknown option {flag}").into()),
        }
    }
    let mut ts = Vec::new();
    let mut ys = Vec::new();
    for (i, line) in std::fs::read_to_string(&path)?.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() {
            continue;
        }
        let (t, y) = line
            .split_once(',')
            .ok_or(format!("{path}:{}: expected t,y", i + 1))?;
        ts.push(t.trim().parse::<f64>()?);
        ys.push(y.trim().parse::<f64>()?);
    }
    let (lo, hi) = ts
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &t| {
            (a.min(t), b.max(t))
        });
    let config = SegmenterConfig {
        max_particles: n,
        kept_particles: m,
        ..SegmenterConfig::regression(k, NoisePrior::from_variance(s2, 1e-3, 1e4)?)
    };
    let mut best = f64::INFINITY;
    let mut result = Vec::new();
    for _ in 0..repeat.max(1) {
        let start = Instant::now();
        let line = Model::on_state("line", SegmentBasis::polynomial(1, vec![(lo, hi)])?);
        let mut seg = Segmenter::new(vec![line], config.clone())?;
        for (&t, &y) in ts.iter().zip(&ys) {
            seg.step(&[t], y)?;
        }
        result = seg.segments();
        best = best.min(start.elapsed().as_secs_f64());
    }
    let cps: Vec<String> = result.iter().skip(1).map(|s| s.start.to_string()).collect();
    println!("points={}", ys.len());
    println!("changepoints={}", cps.join(","));
    println!("seconds={best:.6}");
    Ok(())
}
