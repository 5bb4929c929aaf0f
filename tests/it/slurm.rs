//! `lfo eval chain` sharded over a real Slurm cluster: the job array of
//! `scripts/slurm/submit.sh` and its merge job, on the one-node cluster of
//! `scripts/slurm/local-cluster.sh` (CI starts it), must give the unsharded run's output byte
//! for byte.

use super::video_common::{assert_ok, root};
use std::process::Command;
use std::time::{Duration, Instant};

/// Whether a Slurm cluster answers here; with LFO_REQUIRE_SLURM=1 it must.
fn cluster() -> bool {
    let up = std::env::var_os("SLURM_CONF").is_some()
        && Command::new("sinfo")
            .args(["-h", "-o", "%a"])
            .output()
            .is_ok_and(|o| o.status.success() && String::from_utf8_lossy(&o.stdout).contains("up"));
    if !up && std::env::var("LFO_REQUIRE_SLURM").as_deref() == Ok("1") {
        panic!("LFO_REQUIRE_SLURM=1 but no Slurm cluster answers (SLURM_CONF, sinfo)");
    }
    up
}

/// Waits until Slurm no longer lists job `id` (finished, failed or cancelled), at most
/// `limit`, and returns its final state (from `scontrol`, "gone" once forgotten); a job left
/// waiting on a dependency that can no longer be met is cancelled and returned as
/// "DependencyNeverSatisfied".
fn wait_for(id: &str, limit: Duration) -> String {
    let start = Instant::now();
    loop {
        let q = Command::new("squeue")
            .args(["-h", "-j", id, "-o", "%T %r"])
            .output()
            .expect("squeue");
        let listed = String::from_utf8_lossy(&q.stdout).trim().to_owned();
        if listed.contains("DependencyNeverSatisfied") {
            let _ = Command::new("scancel").arg(id).status();
            return "DependencyNeverSatisfied".into();
        }
        if listed.is_empty() || !q.status.success() {
            let s = Command::new("scontrol")
                .args(["show", "job", id])
                .output()
                .expect("scontrol");
            let text = String::from_utf8_lossy(&s.stdout).to_string();
            return text
                .split_whitespace()
                .find_map(|w| w.strip_prefix("JobState=").map(str::to_owned))
                .unwrap_or_else(|| "gone".into());
        }
        if start.elapsed() > limit {
            let _ = Command::new("scancel").arg(id).status();
            panic!("job {id} still {listed} after {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(500));
    }
}

/// Runs a command and asserts that it succeeded, its stderr the message where not.
fn succeeded(cmd: &mut Command) -> std::process::Output {
    let out = cmd.output().unwrap();
    assert_ok(&out);
    out
}

#[test]
fn forty_demos_in_four_shards_on_slurm_merge_into_the_unsharded_result() {
    if !cluster() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("results");
    let seeds = "20000..20040";
    // The scene by its full path: the jobs run in the scratch folder.
    let scene = root().join("scenes/microwave");
    let args = ["--seeds", seeds, "--scene", scene.to_str().unwrap()];
    let submit = succeeded(
        Command::new("bash")
            .arg(root().join("scripts/slurm/submit.sh"))
            .args(["4", out.to_str().unwrap(), "--"])
            .args(args)
            .current_dir(dir.path())
            .env("LFO", env!("CARGO_BIN_EXE_lfo")),
    );
    let ids = String::from_utf8_lossy(&submit.stdout).to_string();
    let ids: Vec<&str> = ids.split_whitespace().collect();
    assert_eq!(ids.len(), 2, "{ids:?}");
    let merge = wait_for(ids[1], Duration::from_secs(1500));
    let shards: Vec<String> = (1..=4)
        .map(|k| {
            let log = dir
                .path()
                .join(format!("lfo-eval-chain-{}_{k}.out", ids[0]));
            format!(
                "shard {k}: {}",
                std::fs::read_to_string(&log).unwrap_or_default()
            )
        })
        .collect();
    assert_eq!(
        merge,
        "COMPLETED",
        "merge job: {merge}\n{}",
        shards.join("\n")
    );
    for k in 1..=4 {
        assert!(
            out.join(format!("shards/shard-{k}.json")).is_file(),
            "shard {k} wrote no result"
        );
    }
    let whole = succeeded(
        Command::new(env!("CARGO_BIN_EXE_lfo"))
            .args(["eval", "chain", "--json"])
            .args(args)
            .current_dir(dir.path()),
    );
    let merged = std::fs::read(out.join("eval.json")).unwrap();
    assert_eq!(
        merged, whole.stdout,
        "the merged shards differ from the unsharded run"
    );
    let text = std::fs::read_to_string(out.join("eval.txt")).unwrap();
    assert!(text.contains("40"), "{text}");
}
