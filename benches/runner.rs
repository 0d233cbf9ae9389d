//! The campaign runner's overhead: one batch of 4096 cases flown by the kernel alone, and the
//! same batch through the runner (expansion, dispersion draws, Parquet, fsync, journal).
//!
//! `cargo bench -p reentry-bench --bench runner`; the ratio of the two medians is the runner's overhead.

use std::hint::black_box;
use std::path::{Path, PathBuf};

use criterion::{criterion_group, criterion_main, Criterion};
use reentry::campaign::expand::Expansion;
use reentry::campaign::runner::fly_case;
use reentry::campaign::runner::Watch;
use reentry::campaign::shard::Shard;
use reentry::campaign::spec::parse_spec;
use reentry::store::run::{run, RunOptions};

const SPEC: &str = r#"
name = "bench-runner"
seed = 1
vehicles = ["sphere-cone-45", "sphere-cone-60", "truncated-sphere"]
[design]
kind = "latin-hypercube"
samples = 1365
[factors]
alpha_deg = { distribution = "uniform", min = -8.0, max = 0.0 }
gamma_deg = { distribution = "uniform", min = -7.2, max = -5.8 }
[dispersions]
density_scale_pct = { distribution = "normal", sd = 5.0 }
density_profile = true
mass_pct = { distribution = "normal", sd = 1.0 }
cd_pct = { distribution = "normal", sd = 3.0 }
gamma_deg = { distribution = "normal", sd = 0.05 }
[output]
batch_size = 4096
"#;

fn benches(c: &mut Criterion) {
    let spec = parse_spec(SPEC, Path::new("bench-runner.toml")).unwrap();
    let exp = Expansion::new(&spec);
    let n = exp.total_cases(); // 4095 cases: one batch
    let mut g = c.benchmark_group("batch_4096");
    g.sample_size(10);
    g.bench_function("kernel_only", |b| {
        b.iter(|| {
            for id in 0..n {
                black_box(fly_case(&exp, &spec, id, false, 1.0));
            }
        })
    });
    let dir: PathBuf = std::env::temp_dir().join("reentry-bench-runner");
    let opts = RunOptions {
        output_dir: dir.clone(),
        threads: Some(1),
        shard: Shard::WHOLE,
        fresh: true,
        watch: Watch::default(),
    };
    g.bench_function("runner_to_parquet", |b| {
        b.iter(|| black_box(run(&spec, &opts).unwrap()))
    });
    g.finish();
    let _ = std::fs::remove_dir_all(dir);
}

criterion_group!(runner, benches);
criterion_main!(runner);
