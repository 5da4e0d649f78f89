//! `gridnav eval` on a real Slurm cluster: the test stands up a one-node cluster on this machine
//! (munged, slurmctld and slurmd from Debian's `slurm-wlm` and `munge`, a generated slurm.conf
//! for this host), submits the array script the repo ships (`scripts/slurm/sweep.sbatch`, the
//! one docs/evaluation.md shows), merges the shards and checks the merged folder is byte for byte
//! one unsharded run. Then it kills one array task part-way, checks that merge refuses the shard
//! it left and writes nothing, resubmits that task alone (the script resumes) and checks the same
//! bytes again. The cluster is stopped after it, whatever happens.
//!
//! Where slurmctld is not installed the test says so and does not run; in CI (`CI` set) that is
//! a failure, as `.ci/run` installs it.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const SCRIPT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/scripts/slurm/sweep.sbatch");

fn installed(program: &str) -> bool {
    Command::new("sh")
        .args(["-c", &format!("command -v {program}")])
        .stdout(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// A port nobody listens on now.
fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port()
}

fn hostname() -> String {
    let o = Command::new("hostname").arg("-s").output().unwrap();
    String::from_utf8(o.stdout).unwrap().trim().to_string()
}

/// A one-node cluster in its own folder: its own munge key and socket, ports, state and logs.
struct Cluster {
    dir: PathBuf,
    conf: PathBuf,
    munged: Child,
}

impl Cluster {
    fn up(dir: &Path) -> Cluster {
        let _ = std::fs::remove_dir_all(dir);
        for d in ["munge", "state", "spool", "log"] {
            std::fs::create_dir_all(dir.join(d)).unwrap();
        }
        use std::os::unix::fs::PermissionsExt;
        // munged insists on a key only its owner can read, in a folder others cannot write.
        let key = dir.join("munge/munge.key");
        let mut bytes = vec![0u8; 1024];
        std::io::Read::read_exact(&mut std::fs::File::open("/dev/urandom").unwrap(), &mut bytes).unwrap();
        std::fs::write(&key, bytes).unwrap();
        std::fs::set_permissions(&key, std::fs::Permissions::from_mode(0o600)).unwrap();
        std::fs::set_permissions(dir.join("munge"), std::fs::Permissions::from_mode(0o711)).unwrap();
        let socket = dir.join("munge/munge.socket");
        let munged = Command::new("munged")
            .arg("--foreground")
            .arg("--force")
            .arg(format!("--socket={}", socket.display()))
            .arg(format!("--key-file={}", key.display()))
            .arg(format!("--log-file={}", dir.join("log/munged.log").display()))
            .arg(format!("--pid-file={}", dir.join("munge/munged.pid").display()))
            .arg(format!("--seed-file={}", dir.join("munge/seed").display()))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("munged starts");
        wait_for("munged's socket", Duration::from_secs(20), || socket.exists());
        let host = hostname();
        let cpus = std::thread::available_parallelism().map_or(1, |n| n.get());
        let d = dir.display();
        let conf = dir.join("slurm.conf");
        std::fs::write(
            &conf,
            format!(
                "ClusterName=gridnav-test\n\
                 SlurmctldHost={host}(127.0.0.1)\n\
                 SlurmctldPort={}\n\
                 SlurmdPort={}\n\
                 SlurmUser=root\n\
                 SlurmdUser=root\n\
                 AuthType=auth/munge\n\
                 CredType=cred/munge\n\
                 AuthInfo=socket={}\n\
                 StateSaveLocation={d}/state\n\
                 SlurmdSpoolDir={d}/spool\n\
                 SlurmctldPidFile={d}/slurmctld.pid\n\
                 SlurmdPidFile={d}/slurmd.pid\n\
                 SlurmctldLogFile={d}/log/slurmctld.log\n\
                 SlurmdLogFile={d}/log/slurmd.log\n\
                 ProctrackType=proctrack/linuxproc\n\
                 TaskPlugin=task/none\n\
                 SelectType=select/cons_tres\n\
                 SelectTypeParameters=CR_CPU\n\
                 SchedulerType=sched/builtin\n\
                 JobCompType=jobcomp/none\n\
                 AccountingStorageType=accounting_storage/none\n\
                 JobAcctGatherType=jobacct_gather/none\n\
                 MpiDefault=none\n\
                 SwitchType=switch/none\n\
                 ReturnToService=2\n\
                 KillWait=2\n\
                 NodeName={host} NodeAddr=127.0.0.1 CPUs={cpus} State=UNKNOWN\n\
                 PartitionName=test Nodes={host} Default=YES MaxTime=INFINITE State=UP\n",
                free_port(),
                free_port(),
                socket.display()
            ),
        )
        .unwrap();
        let cluster = Cluster { dir: dir.to_path_buf(), conf, munged };
        // -c: a clean start, no jobs from an earlier state.
        assert!(cluster.slurm("slurmctld").arg("-c").status().unwrap().success(), "slurmctld starts");
        assert!(cluster.slurm("slurmd").status().unwrap().success(), "slurmd starts");
        wait_for("the node to be idle", Duration::from_secs(60), || {
            let o = cluster.slurm("sinfo").args(["-h", "-o", "%t"]).output().unwrap();
            String::from_utf8_lossy(&o.stdout).trim() == "idle"
        });
        cluster
    }

    /// A Slurm command on this cluster.
    fn slurm(&self, program: &str) -> Command {
        let mut c = Command::new(program);
        c.env("SLURM_CONF", &self.conf);
        c
    }

    /// Whether job `id` (any of its tasks) is still queued or running.
    fn running(&self, id: &str) -> bool {
        let o = self.slurm("squeue").args(["-h", "-j", id, "-o", "%i"]).output().unwrap();
        !String::from_utf8_lossy(&o.stdout).trim().is_empty()
    }

    fn logs(&self) -> String {
        let mut text = String::new();
        for f in ["slurmctld.log", "slurmd.log"] {
            let log = std::fs::read_to_string(self.dir.join("log").join(f)).unwrap_or_default();
            let tail: Vec<&str> = log.lines().rev().take(15).collect();
            text += &format!("--- {f}\n{}\n", tail.into_iter().rev().collect::<Vec<_>>().join("\n"));
        }
        text
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        let _ = self.slurm("scontrol").arg("shutdown").status();
        for pid in ["slurmctld.pid", "slurmd.pid"] {
            if let Ok(p) = std::fs::read_to_string(self.dir.join(pid)) {
                let _ = Command::new("kill").arg(p.trim()).status();
            }
        }
        let _ = self.munged.kill();
        let _ = self.munged.wait();
    }
}

fn wait_for(what: &str, limit: Duration, mut done: impl FnMut() -> bool) {
    let t = Instant::now();
    while !done() {
        assert!(t.elapsed() < limit, "waited {limit:?} for {what}");
        std::thread::sleep(Duration::from_millis(100));
    }
}

fn gridnav() -> Command {
    Command::new(env!("CARGO_BIN_EXE_gridnav"))
}

/// Runs the shipped array script on tasks `array` of 4 shards; with `wait`, until they end.
fn submit(cluster: &Cluster, work: &Path, array: &str, wait: bool) -> String {
    let mut c = cluster.slurm("sbatch");
    c.arg("--parsable")
        .arg(format!("--array={array}"))
        .arg("--cpus-per-task=1")
        .arg(format!("--chdir={}", work.display()))
        .arg(format!("--output={}/task-%a.log", work.display()))
        .env("GRIDNAV", env!("CARGO_BIN_EXE_gridnav"));
    if wait {
        c.arg("--wait");
    }
    let o = c.arg(SCRIPT).args(["sweep.toml", "4"]).output().unwrap();
    assert!(
        o.status.success(),
        "sbatch --array={array}: {}\n{}",
        String::from_utf8_lossy(&o.stderr),
        cluster.logs()
    );
    String::from_utf8(o.stdout).unwrap().trim().split(';').next().unwrap().to_string()
}

fn merge(work: &Path, out: &str) -> std::process::Output {
    let mut c = gridnav();
    c.current_dir(work).args(["eval", "merge"]);
    for k in 1..=4 {
        c.arg(format!("shards/{k}"));
    }
    c.args(["--out", out]).output().unwrap()
}

#[test]
fn an_array_job_merges_to_one_runs_bytes_and_a_killed_task_resumes() {
    if !installed("slurmctld") {
        assert!(std::env::var_os("CI").is_none(), "CI must have Slurm: .ci/run installs slurm-wlm and munge");
        eprintln!("slurmctld is not installed (Debian's slurm-wlm): the Slurm test did not run");
        return;
    }
    let root = std::env::temp_dir().join(format!("gridnav-slurm-{}", std::process::id()));
    let cluster = Cluster::up(&root.join("cluster"));
    let work = root.join("work");
    std::fs::create_dir_all(&work).unwrap();
    // Long enough that a task can be caught part-way: four shards of 6,000 runs.
    std::fs::write(
        work.join("sweep.toml"),
        "name = \"slurm test\"\ncases = [\"A1\", \"B2\"]\nmodes = [\"follow\", \"plan-while-driving\"]\nnoise = [0.0, 0.1, 0.2]\nseeds = 2000\n",
    )
    .unwrap();
    let whole = gridnav()
        .current_dir(&work)
        .args(["eval", "--experiment", "sweep.toml", "--out", "whole", "--quiet"])
        .output()
        .unwrap();
    assert!(whole.status.success(), "{}", String::from_utf8_lossy(&whole.stderr));
    let expected = common::snapshot(&work.join("whole"));

    // The whole array, waited for.
    submit(&cluster, &work, "1-4", true);
    let o = merge(&work, "merged");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(common::snapshot(&work.join("merged")), expected, "the merged shards differ from one run");

    // Again, with task 3 killed after its first rows.
    std::fs::remove_dir_all(work.join("shards")).unwrap();
    let job = submit(&cluster, &work, "1-4", false);
    let rows = work.join("shards/3/runs.csv");
    wait_for("task 3's first rows", Duration::from_secs(300), || {
        std::fs::read_to_string(&rows).is_ok_and(|t| t.lines().count() > 1)
    });
    let cancel = cluster.slurm("scancel").arg(format!("{job}_3")).status().unwrap();
    assert!(cancel.success());
    wait_for("the array to end", Duration::from_secs(300), || !cluster.running(&job));
    let left = std::fs::read_to_string(&rows).unwrap().lines().count() - 1;
    assert!(left < 6000, "task 3 finished before it was killed: make the shards longer");
    let o = merge(&work, "refused");
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("shard 3/4 is incomplete"), "{err}");
    assert!(!work.join("refused").exists(), "a refused merge wrote {:?}", work.join("refused"));

    // Task 3 alone, resubmitted: it resumes where its rows end.
    submit(&cluster, &work, "3", true);
    let o = merge(&work, "resumed");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(common::snapshot(&work.join("resumed")), expected, "the resumed shards differ from one run");
    eprintln!("task 3 was killed after {left} of its 6000 runs and resumed");
    drop(cluster);
    let _ = std::fs::remove_dir_all(&root);
}

/// The docs show the script the test submits, word for word.
#[test]
fn the_docs_show_the_shipped_script() {
    let script = std::fs::read_to_string(SCRIPT).unwrap();
    let docs = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/evaluation.md")).unwrap();
    assert!(docs.contains(&script), "docs/evaluation.md must show scripts/slurm/sweep.sbatch as it is");
}
