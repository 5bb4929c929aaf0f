use lfo::scene::Scene;
use lfo::sim::{simulate, SimOptions};
use lfo::task::TaskModel;
use std::path::Path;

#[test]
fn explore() {
    let scene = Scene::load(Path::new("scenes/microwave")).unwrap();
    let name = std::env::var("TASK").unwrap_or("heat-cup".into());
    let task = TaskModel::load(Path::new(&format!("scenes/microwave/tasks/{name}.json"))).unwrap();
    let t = std::time::Instant::now();
    let run = simulate(&scene, &task, SimOptions::default()).unwrap();
    let wall = t.elapsed().as_secs_f64();
    for o in &run.outcomes {
        println!(
            "{} {:?} ok={} [{:.2}-{:.2}] slip {:.2} mm: {}",
            o.index, o.action, o.ok, o.start, o.end, o.max_slip_mm, o.message
        );
    }
    println!("failure {:?}", run.failure);
    for s in &run.contact_states {
        println!("{:.2}-{:.2} {}", s.start, s.end, s.state);
    }
    println!(
        "final {:?} {:?}",
        run.final_object_poses, run.final_articulations
    );
    println!(
        "steps {} wall {:.2} s = {:.0} steps/s, {:.1}x",
        run.steps,
        wall,
        run.steps as f64 / wall,
        run.steps as f64 * run.dt / wall
    );
}

#[test]
fn probe() {
    let Ok(p) = std::env::var("PROBE") else {
        return;
    };
    let v: Vec<f64> = p.split(',').map(|x| x.parse().unwrap()).collect();
    let scene = Scene::load(Path::new("scenes/microwave")).unwrap();
    let mut chain = scene.chain();
    chain.rest = Some(scene.robot_config.home.clone());
    for z in [0.33, 0.36, 0.40] {
        let pose = lfo::geom::Pose::new([v[0], v[1], z], [0.0, 1.5708, v[2]]).to_dpose();
        let r = chain.ik(&pose, &scene.robot_config.home);
        println!(
            "z {z}: {:?}",
            r.map(|q| chain.limit_margin(&q)).map_err(|e| e.to_string())
        );
    }
}

#[test]
fn probe_grid() {
    let Ok(p) = std::env::var("GRID") else { return };
    let v: Vec<f64> = p.split(',').map(|x| x.parse().unwrap()).collect();
    let scene = Scene::load(Path::new("scenes/microwave")).unwrap();
    let chain = scene.chain();
    let target = lfo::geom::Pose::new([v[0], v[1], v[2]], [0.0, 1.5708, v[3]]).to_dpose();
    let mut best = (1e9, vec![]);
    let n = 40;
    for a in 0..n {
        for b in 0..n {
            for c in 0..n {
                for d in [-0.785, 0.785, 2.356, -2.356] {
                    let j = &chain.joints;
                    let q2 = j[1].lower + (j[1].upper - j[1].lower) * a as f64 / (n - 1) as f64;
                    let q4 = j[3].lower + (j[3].upper - j[3].lower) * b as f64 / (n - 1) as f64;
                    let q6 = j[5].lower + (j[5].upper - j[5].lower) * c as f64 / (n - 1) as f64;
                    let q = vec![v[3], q2, 0.0, q4, 0.0, q6, d];
                    let (dp, da) = chain.pose_error(&q, &target);
                    if dp + 0.1 * da < best.0 {
                        best = (dp + 0.1 * da, q);
                    }
                }
            }
        }
    }
    println!(
        "grid best {:?} err {:?}",
        best.1,
        chain.pose_error(&best.1, &target)
    );
    let r = chain.ik(&target, &best.1);
    println!(
        "ik from grid: {:?}",
        r.map(|q| (q.clone(), chain.pose_error(&q, &target)))
            .map_err(|e| e.to_string())
    );
}

#[test]
fn probe_random() {
    let Ok(p) = std::env::var("RAND") else { return };
    let v: Vec<f64> = p.split(',').map(|x| x.parse().unwrap()).collect();
    let scene = Scene::load(Path::new("scenes/microwave")).unwrap();
    let chain = scene.chain();
    let target = lfo::geom::Pose::new([v[0], v[1], v[2]], [0.0, 1.5708, v[3]]).to_dpose();
    let mut rng = lfo::sim::control::SplitMix(7);
    let mut best = (1e9, vec![]);
    for _ in 0..300000 {
        let q: Vec<f64> = chain
            .joints
            .iter()
            .map(|j| j.lower + rng.next() * (j.upper - j.lower))
            .collect();
        let (dp, da) = chain.pose_error(&q, &target);
        if dp + 0.1 * da < best.0 {
            best = (dp + 0.1 * da, q);
        }
    }
    println!(
        "rand best {:?} err {:?}",
        best.1,
        chain.pose_error(&best.1, &target)
    );
    let mut q = best.1.clone();
    let ok = chain.ik_iterate(&target, &mut q, 500);
    println!(
        "refine ok {ok} {:?} err {:?}",
        q,
        chain.pose_error(&q, &target)
    );
}

#[test]
fn probe_workspace() {
    if std::env::var("WS").is_err() {
        return;
    }
    let scene = Scene::load(Path::new("scenes/microwave")).unwrap();
    let chain = scene.chain();
    let mut rng = lfo::sim::control::SplitMix(9);
    let mut cells = std::collections::BTreeMap::new();
    for _ in 0..3000000 {
        let q: Vec<f64> = chain
            .joints
            .iter()
            .map(|j| j.lower + rng.next() * (j.upper - j.lower))
            .collect();
        let t = chain.fk(&q);
        let a = t.rotation * rapier3d::glamx::DVec3::Z;
        let y = t.rotation * rapier3d::glamx::DVec3::Y;
        if a.x > 0.99 && y.z.abs() < 0.15 && t.translation.y.abs() < 0.1 {
            let key = (
                (t.translation.x * 10.0).round() as i64,
                (t.translation.z * 10.0).round() as i64,
            );
            *cells.entry(key).or_insert(0) += 1;
        }
    }
    for (k, n) in cells {
        println!("x {:.1} z {:.1}: {n}", k.0 as f64 / 10.0, k.1 as f64 / 10.0);
    }
}
