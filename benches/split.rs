//! Splitting a 1-hour, 30 Hz two-hand demonstration, and reading it from MCAP.

use criterion::{criterion_group, criterion_main, Criterion};
use lfo::split::{split_velocity, HandChoice, VelocityParams};
use lfo::synth::reaches::{random_demo, Noise};

fn bench(c: &mut Criterion) {
    let demo = random_demo(3600.0, 30.0, &Noise::default(), 1);
    let mut g = c.benchmark_group("split_1h_30hz");
    g.sample_size(20);
    for (name, hand, localize) in [
        ("right", HandChoice::Right, true),
        ("right_no_localize", HandChoice::Right, false),
        ("both", HandChoice::Both, true),
    ] {
        let p = VelocityParams {
            hand,
            localize,
            ..Default::default()
        };
        g.bench_function(name, |b| b.iter(|| split_velocity(&demo, &p).unwrap()));
    }
    g.finish();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("hour.mcap");
    lfo::demo::mcap::write(&demo, &path, &Default::default()).unwrap();
    let mut g = c.benchmark_group("mcap_1h");
    g.sample_size(10);
    g.bench_function("read", |b| b.iter(|| lfo::demo::mcap::read(&path).unwrap()));
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
