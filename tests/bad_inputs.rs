//! Every file and command line in tests/bad_inputs/cases.tsv must fail with its exit code and an
//! error naming what is wrong (file, line, field), never a panic, a hang or a partial output.

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

#[test]
fn every_bad_input_gets_its_error() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/bad_inputs");
    let cases = std::fs::read_to_string(dir.join("cases.tsv")).unwrap();
    let out_dir = std::env::temp_dir().join(format!("gridnav-bad-{}", std::process::id()));
    std::fs::create_dir_all(&out_dir).unwrap();
    let mut checked = 0;
    for line in cases.lines().filter(|l| !l.starts_with('#') && !l.trim().is_empty()) {
        let cols: Vec<&str> = line.split('\t').collect();
        let [name, code, needle, args] = cols[..] else { panic!("bad line in cases.tsv: {line}") };
        let args: Vec<String> =
            args.split(' ').map(|a| a.replace("{}", &dir.display().to_string())).collect();
        let png = out_dir.join(format!("{checked}.png"));
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_gridnav"));
        cmd.args(&args);
        if args[0] == "plan" {
            cmd.arg("--png").arg(&png);
        }
        let t = Instant::now();
        let out = cmd.output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(t.elapsed() < Duration::from_secs(20), "{name}: took {:?}", t.elapsed());
        assert!(!stderr.contains("panicked"), "{name}: panicked:\n{stderr}");
        assert_eq!(out.status.code(), Some(code.parse().unwrap()), "{name}: {args:?}\n{stderr}");
        assert!(stderr.contains(needle), "{name}: expected `{needle}` in:\n{stderr}");
        if code == "2" {
            assert!(!png.exists(), "{name}: a failed run left {}", png.display());
        }
        checked += 1;
    }
    let leftovers: Vec<_> = std::fs::read_dir(&out_dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".tmp-"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
    std::fs::remove_dir_all(&out_dir).unwrap();
    assert!(checked >= 40, "only {checked} cases");
}
