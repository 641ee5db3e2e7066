//! `run-scenario <scenario>` writes one MCAP log per variant: complete and valid when the run
//! finishes, byte-identical from run to run, and still readable when the run is killed.

mod common;

use common::{root, run, scratch, stderr};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use logbook::verify::{check, scan};

/// Runs `run-scenario` writing into `out`; it must succeed.
fn run_into(out: &Path, args: &[&str]) {
    let out = out.to_str().expect("a UTF-8 temporary path");
    let o = run(&[args, &["--out", out]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
}

const SHORT: [&str; 7] = [
    "compress-5mm",
    "--variant",
    "joint-a1-loop",
    "--variant",
    "operational-a1-rigid",
    "--duration",
    "0.3",
];

#[test]
fn every_variant_writes_a_complete_valid_log_and_the_same_bytes_twice() {
    let (a, b) = (scratch("logs", "a"), scratch("logs", "b"));
    run_into(&a, &SHORT);
    run_into(&b, &SHORT);
    for variant in ["joint-a1-loop", "operational-a1-rigid"] {
        let file = format!("compress-5mm/{variant}.mcap");
        let bytes = std::fs::read(a.join(&file)).unwrap();
        let problems = check(&scan(&bytes), 150, 2);
        assert!(problems.is_empty(), "{variant}: {problems:#?}");
        assert!(
            bytes == std::fs::read(b.join(&file)).unwrap(),
            "{variant}: the two logs differ"
        );
    }
}

#[test]
fn a_run_killed_with_sigkill_leaves_a_log_that_streams() {
    let out = scratch("logs", "kill");
    let log = out.join("compress-5mm/joint-a1.mcap");
    let mut child = Command::new(env!("CARGO_BIN_EXE_run-scenario"))
        .args(["compress-5mm", "--variant", "joint-a1", "--duration", "60"])
        .arg("--out")
        .arg(&out)
        .current_dir(root())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // A flush (100 ticks) adds ~100 kB: wait for a few of them.
    let start = Instant::now();
    let grown = loop {
        let size = std::fs::metadata(&log).map_or(0, |m| m.len());
        if size > 400_000 {
            break true;
        }
        if start.elapsed() > Duration::from_secs(60) || child.try_wait().unwrap().is_some() {
            break false;
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    child.kill().unwrap(); // SIGKILL on Unix
    let status = child.wait().unwrap();
    assert!(grown, "the log did not grow past 400 kB ({status})");
    assert!(!status.success(), "the run finished before the kill");
    let bytes = std::fs::read(&log).unwrap();
    let s = scan(&bytes);
    let tf = s.topics.get("/tf").map_or(0, |t| t.count);
    assert!(tf >= 300, "{tf} ticks streamed from {} bytes", bytes.len());
    assert!(tf < 30_000, "the run was not cut");
    for t in logbook::tick_topics(2) {
        let n = s.topics[&t].count;
        assert!(n + 1 >= tf && n <= tf, "{t}: {n} vs {tf}");
        assert!(s.topics[&t].strictly_increasing, "{t}");
        assert_eq!(s.topics[&t].invalid, 0, "{t}");
    }
    assert!(s.robot_description.is_some());
    assert!(s.metadata.contains_key("run"));
    assert!(s.summary_messages.is_none(), "a killed run has no summary");
}

/// Reads one WebSocket frame (server frames are unmasked): (opcode, payload).
fn read_frame(s: &mut std::net::TcpStream) -> (u8, Vec<u8>) {
    use std::io::Read;
    let mut h = [0u8; 2];
    s.read_exact(&mut h).unwrap();
    let mut len = (h[1] & 0x7f) as u64;
    if len == 126 {
        let mut b = [0u8; 2];
        s.read_exact(&mut b).unwrap();
        len = u16::from_be_bytes(b) as u64;
    } else if len == 127 {
        let mut b = [0u8; 8];
        s.read_exact(&mut b).unwrap();
        len = u64::from_be_bytes(b);
    }
    let mut data = vec![0u8; len as usize];
    s.read_exact(&mut data).unwrap();
    (h[0] & 0x0f, data)
}

/// Sends a masked text frame.
fn send_text(s: &mut std::net::TcpStream, text: &str) {
    use std::io::Write;
    let mask = [0x12u8, 0x34, 0x56, 0x78];
    let body = text.as_bytes();
    let mut f = vec![0x81u8];
    if body.len() < 126 {
        f.push(0x80 | body.len() as u8);
    } else {
        f.push(0x80 | 126);
        f.extend_from_slice(&(body.len() as u16).to_be_bytes());
    }
    f.extend_from_slice(&mask);
    f.extend(body.iter().enumerate().map(|(i, b)| b ^ mask[i % 4]));
    s.write_all(&f).unwrap();
}

#[test]
fn live_serves_the_same_topics_on_a_local_websocket() {
    use std::io::{BufRead, BufReader, Read, Write};
    let out = scratch("logs", "live");
    let mut child = Command::new(env!("CARGO_BIN_EXE_run-scenario"))
        .args(["compress-5mm", "--variant", "joint-a1", "--duration", "1.5"])
        .args(["--live", "--port", "0", "--pace", "realtime"])
        .arg("--out")
        .arg(&out)
        .current_dir(root())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut err = BufReader::new(child.stderr.take().unwrap());
    // The first lines say the logs' bound, then the address.
    let mut line = String::new();
    while !line.contains("ws://") && err.read_line(&mut line).unwrap() > 0 {}
    let port: u16 = line
        .rsplit_once("ws://127.0.0.1:")
        .and_then(|(_, r)| r.split_whitespace().next())
        .and_then(|p| p.parse().ok())
        .unwrap_or_else(|| panic!("no port in {line:?}"));
    let mut s = std::net::TcpStream::connect(("127.0.0.1", port)).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
    write!(
        s,
        "GET / HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n\
         Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\
         Sec-WebSocket-Protocol: foxglove.sdk.v1\r\n\r\n"
    )
    .unwrap();
    let mut head = Vec::new();
    while !head.ends_with(b"\r\n\r\n") {
        let mut b = [0u8; 1];
        s.read_exact(&mut b).unwrap();
        head.push(b[0]);
    }
    let head = String::from_utf8_lossy(&head);
    assert!(head.starts_with("HTTP/1.1 101"), "{head}");
    // serverInfo, then the advertised channels: the log's topics.
    let mut topics = std::collections::BTreeMap::new();
    let expected: Vec<String> = (logbook::tick_topics(2).into_iter())
        .chain(logbook::ONCE_TOPICS.iter().map(|t| t.to_string()))
        .collect();
    while topics.len() < expected.len() {
        let (op, data) = read_frame(&mut s);
        if op == 1 {
            let v: serde_json::Value = serde_json::from_slice(&data).unwrap();
            if v["op"] == "advertise" {
                for c in v["channels"].as_array().unwrap() {
                    topics.insert(
                        c["topic"].as_str().unwrap().to_string(),
                        c["id"].as_u64().unwrap(),
                    );
                }
            }
        }
    }
    for t in &expected {
        assert!(topics.contains_key(t), "{t} not advertised: {topics:?}");
    }
    // A late subscriber still gets the URDF (logged at t = 0, before it connected).
    send_text(
        &mut s,
        &format!(
            r#"{{"op":"subscribe","subscriptions":[{{"id":7,"channelId":{}}}]}}"#,
            topics["/robot_description"]
        ),
    );
    let urdf = loop {
        let (op, data) = read_frame(&mut s);
        if op == 2 && data[0] == 1 && data[1..5] == 7u32.to_le_bytes() {
            break String::from_utf8_lossy(&data[13..]).into_owned();
        }
    };
    assert!(
        urdf.contains("arm2_base_link"),
        "{}",
        &urdf[..urdf.len().min(200)]
    );
    drop(s);
    let status = child.wait().unwrap();
    assert!(status.success());
    let bytes = std::fs::read(out.join("compress-5mm/joint-a1.mcap")).unwrap();
    let problems = check(&scan(&bytes), 750, 2);
    assert!(problems.is_empty(), "{problems:#?}");
}

/// Runs the command line with `args`, killed (and the test failed) if it takes over `limit`:
/// a run that must fail before it simulates would otherwise run for its whole duration.
fn run_within(args: &[&str], limit: Duration) -> std::process::Output {
    within(
        Command::new(env!("CARGO_BIN_EXE_run-scenario")).args(args),
        limit,
    )
}

/// `command`'s output, killed (and the test failed) if it takes over `limit`.
fn within(command: &mut Command, limit: Duration) -> std::process::Output {
    let mut child = command
        .current_dir(root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary runs");
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > limit {
            child.kill().unwrap();
            panic!("{command:?} still running after {limit:?}: it simulated before failing");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

#[test]
fn an_output_folder_that_cannot_be_written_fails_before_the_first_step() {
    // /dev/full is a file: nothing can be made under it. A simulated day would take hours of
    // wall clock: the run ends within the limit only by failing before it steps.
    for (args, path) in [
        (
            vec![
                "compress-5mm",
                "--duration",
                "86400",
                "--out",
                "/dev/full/out",
            ],
            "/dev/full/out/compress-5mm",
        ),
        (
            vec![
                "spatial-squeeze",
                "--duration",
                "86400",
                "--out",
                "/dev/full/out",
            ],
            "/dev/full/out/spatial-squeeze",
        ),
    ] {
        let o = run_within(&args, Duration::from_secs(30));
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{err}");
        assert!(err.contains(path) && err.contains("cannot create"), "{err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}

#[test]
fn a_disk_that_fills_up_stops_the_run_at_once_and_the_log_reads_up_to_the_cut() {
    // A 1 MB file-size limit (512-byte blocks of POSIX sh) with SIGXFSZ ignored: the write past
    // it fails with EFBIG, as on a full disk. The run asks for a simulated day, past the check
    // of its bound (hundreds of GB) against the free space, which would refuse it up front.
    let out = scratch("logs", "full-disk");
    let o = within(
        Command::new("sh")
            .arg("-c")
            .arg("trap '' XFSZ; ulimit -f 2000; exec \"$0\" \"$@\"")
            .arg(env!("CARGO_BIN_EXE_run-scenario"))
            .args([
                "compress-5mm",
                "--variant",
                "joint-a1",
                "--duration",
                "86400",
                "--skip-space-check",
            ])
            .arg("--out")
            .arg(&out)
            .current_dir(root()),
        Duration::from_secs(30),
    );
    let err = stderr(&o);
    let log = out.join("compress-5mm/joint-a1.mcap");
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains(&log.display().to_string()), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(!out.join("compress-5mm/summary.json").exists());
    // Readable up to the cut: every tick topic within one message of /tf, all of them valid.
    let bytes = std::fs::read(&log).unwrap();
    assert!(bytes.len() <= 2000 * 512, "{} bytes", bytes.len());
    let s = scan(&bytes);
    let tf = s.topics.get("/tf").map_or(0, |t| t.count);
    assert!(tf >= 100, "{tf} ticks before the cut");
    for t in logbook::tick_topics(2) {
        let n = s.topics[&t].count;
        assert!(n + 1 >= tf && n <= tf, "{t}: {n} vs {tf}");
        assert_eq!(s.topics[&t].invalid, 0, "{t}");
    }
    assert!(s.robot_description.is_some());
}

#[test]
fn a_run_beyond_a_simulated_day_needs_long_and_no_logs_writes_the_summary_alone() {
    let out = scratch("logs", "long-and-no-logs");
    let o = run_within(
        &[
            "compress-5mm",
            "--duration",
            "1e9",
            "--out",
            out.to_str().unwrap(),
        ],
        Duration::from_secs(30),
    );
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("duration: 1000000000 s is more than a simulated day (86400 s): pass --long"),
        "{err}"
    );
    assert!(!out.join("compress-5mm").exists(), "nothing written");
    let o = run(&[
        "compress-5mm",
        "--variant",
        "joint-a1",
        "--duration",
        "0.1",
        "--no-logs",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let written: Vec<_> = std::fs::read_dir(out.join("compress-5mm"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert_eq!(written, ["summary.json"]);
    assert!(common::stdout(&o).contains("logs: none (--no-logs)"));
    let o = run(&[
        "compress-5mm",
        "--variant",
        "joint-a1",
        "--no-logs",
        "--live",
    ]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "--live needs the log: {}",
        stderr(&o)
    );
}

#[test]
fn logs_that_would_not_fit_are_refused_with_both_sizes_before_the_first_step() {
    // 10⁷ s simulated: 5·10⁹ ticks of a few kB each, far beyond any disk. Refused at once.
    let out = scratch("logs", "no-space");
    let o = run_within(
        &[
            "compress-5mm",
            "--variant",
            "joint-a1",
            "--duration",
            "1e7",
            "--long",
            "--out",
            out.to_str().unwrap(),
        ],
        Duration::from_secs(30),
    );
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    let dir = out.join("compress-5mm");
    let expected = format!("{}: the logs could take up to ", dir.display());
    assert!(err.contains(&expected), "{err}");
    // Both figures: the bound (tens of TB) and the free space, each with its unit.
    let figures: Vec<&str> = err
        .split(['(', ')', ' '])
        .filter(|w| ["kB", "MB", "GB", "TB", "PB"].contains(w))
        .collect();
    assert_eq!(figures.len(), 2, "{err}");
    assert!(err.contains("TB and the file system has "), "{err}");
    assert!(err.contains("--no-logs"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(!dir.join("joint-a1.mcap").exists(), "no log was made");
    assert!(!dir.join("summary.json").exists());
    // Sixteen variants of 10¹⁸ s: every bound saturates at u64::MAX, and so does their sum.
    let o = run_within(
        &[
            "compress-5mm",
            "--duration",
            "1e18",
            "--long",
            "--out",
            out.to_str().unwrap(),
        ],
        Duration::from_secs(30),
    );
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("the logs could take up to") && !err.contains("panicked"),
        "{err}"
    );

    // The bound is each log's header and its ticks at the longest a tick can be: short runs'
    // summaries record it beside the size written, it grows by the same figure per 100 ticks
    // (0.2 s), and each log stays within it.
    let mut bounds = Vec::new();
    for duration in ["0.2", "0.4", "0.6"] {
        let o = run(&[
            "compress-5mm",
            "--variant",
            "joint-a1",
            "--duration",
            duration,
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let summary: serde_json::Value =
            serde_json::from_slice(&std::fs::read(dir.join("summary.json")).unwrap()).unwrap();
        let log = &summary["logs"][0];
        assert_eq!(log["file"], "joint-a1.mcap");
        let (bytes, bound) = (
            log["bytes"].as_u64().unwrap(),
            log["bytes_bound"].as_u64().unwrap(),
        );
        assert_eq!(
            bytes,
            std::fs::metadata(dir.join("joint-a1.mcap")).unwrap().len()
        );
        assert!(
            bytes < bound,
            "{duration} s: {bytes} written, bound {bound}"
        );
        bounds.push(bound);
    }
    assert_eq!(bounds[1] - bounds[0], bounds[2] - bounds[1], "{bounds:?}");
}

/// A cell of three arms and one of four (the three-arm scenario on the four-arm cell) are
/// logged like two: every variant's log complete and valid for its arms (no `/reference`, the
/// K-arm `/object/wrench` and `/errors`), within the bound the run checked, and the run's last
/// line names the cell's layout.
#[test]
fn runs_of_three_and_four_arms_write_valid_logs_within_their_bounds() {
    let out = scratch("logs", "n-arms");
    for (arms, cell, layout) in [
        (3, "three-arm-cell.toml", "foxglove/three-arm-layout.json"),
        (4, "four-arm-cell.toml", "foxglove/four-arm-layout.json"),
    ] {
        let dir = out.join(format!("arms{arms}"));
        let cell = format!("cell={cell:?}");
        let o = run(&[
            "three-arm-squeeze",
            "--variant",
            "joint-a1",
            "--variant",
            "operational-a05-loop",
            "--set",
            &cell,
            "--duration",
            "0.2",
            "--out",
            dir.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{arms} arms: {}", stderr(&o));
        assert!(
            common::stdout(&o).contains(layout),
            "{}",
            common::stdout(&o)
        );
        let dir = dir.join("three-arm-squeeze");
        let summary: serde_json::Value =
            serde_json::from_slice(&std::fs::read(dir.join("summary.json")).unwrap()).unwrap();
        let logs = summary["logs"].as_array().unwrap();
        assert_eq!(logs.len(), 2);
        for log in logs {
            let file = dir.join(log["file"].as_str().unwrap());
            let bytes = std::fs::read(&file).unwrap();
            let bound = log["bytes_bound"].as_u64().unwrap();
            assert_eq!(log["bytes"].as_u64().unwrap(), bytes.len() as u64);
            assert!(
                (bytes.len() as u64) < bound,
                "{}: bound {bound}",
                file.display()
            );
            let problems = check(&scan(&bytes), 100, arms);
            assert!(problems.is_empty(), "{}: {problems:#?}", file.display());
        }
    }
}

/// [`run_into`]'s printout.
fn printout(out: &Path, args: &[&str]) -> String {
    let out = out.to_str().expect("a UTF-8 temporary path");
    let o = run(&[args, &["--out", out]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    common::stdout(&o)
}

/// The pads' figures of `/grasp/pads` averaged over the ticks of summary.json's window (from
/// `duration − steady_state_window`, as `scenario::grasp::GraspMonitor` takes them): pad `k`'s
/// (normal force, tangential force, friction use).
fn window_means(bytes: &[u8], pad: usize, from: f64) -> [f64; 3] {
    let mut sums = [0.0; 3];
    let mut n = 0.0;
    for m in mcap::MessageStream::new(bytes).unwrap() {
        let m = m.unwrap();
        if m.channel.topic != "/grasp/pads" || (m.log_time as f64) * 1e-9 < from - 1e-9 {
            continue;
        }
        let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
        let p = &v[format!("pad{pad}")];
        for (s, f) in sums
            .iter_mut()
            .zip(["normal_force", "tangential_force", "friction_use"])
        {
            *s += p[f].as_f64().unwrap();
        }
        n += 1.0;
    }
    assert!(n > 0.0);
    sums.map(|s| s / n)
}

/// A contact grasp's run (lift-box: one variant that holds, one that drops the box): each log
/// is valid with `/grasp/pads` on every tick and within its bound, each arm pad's normal force,
/// tangential force and friction use averaged over the window are summary.json's
/// `spatial.grasp.pads` (to float error: the same ticks), and the table gives the outcome beside
/// the predicted one; a welded object's run prints no grasp table and its log has no
/// `/grasp/pads`.
#[test]
fn a_contact_run_logs_the_pads_figures_that_summary_json_averages() {
    let out = scratch("logs", "contact");
    let text = printout(
        &out,
        &["lift-box", "--variant", "a1-mu03", "--variant", "a05-mu03"],
    );
    assert!(text.contains("foxglove/grasp-layout.json"), "{text}");
    let grasp = text.split("\ngrasp: ").nth(1).expect("a grasp table");
    let row = |name: &str| {
        let line = grasp.lines().find(|l| l.starts_with(name)).unwrap();
        line.split_whitespace().collect::<Vec<_>>()
    };
    assert_eq!(row("a1-mu03")[1..3], ["held", "held"]);
    // Dropped at t, beside the predictor's slip.
    let dropped = row("a05-mu03");
    assert_eq!(
        (dropped[1], dropped[2], dropped[4]),
        ("dropped", "at", "slipped")
    );
    let dir = out.join("lift-box");
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("summary.json")).unwrap()).unwrap();
    for (v, log) in
        (summary["variants"].as_array().unwrap().iter()).zip(summary["logs"].as_array().unwrap())
    {
        let name = v["name"].as_str().unwrap();
        let file = dir.join(log["file"].as_str().unwrap());
        let bytes = std::fs::read(&file).unwrap();
        assert!(
            (bytes.len() as u64) < log["bytes_bound"].as_u64().unwrap(),
            "{name}"
        );
        let ticks = (v["sim_time_s"].as_f64().unwrap() / 0.002).round() as u64;
        let s = scan(&bytes);
        let problems = check(&s, ticks, 2);
        assert!(problems.is_empty(), "{name}: {problems:#?}");
        assert_eq!(s.topics["/grasp/pads"].count, ticks, "{name}");
        let g = &v["spatial"]["grasp"];
        // lift-box's steady_state_window: 0.5 s.
        let from = v["sim_time_s"].as_f64().unwrap() - 0.5;
        for k in 0..2 {
            let logged = window_means(&bytes, k + 1, from);
            let p = &g["pads"][k];
            for (got, field) in
                logged
                    .iter()
                    .zip(["normal_force", "tangential_force", "friction_use"])
            {
                let want = p[field].as_f64().unwrap();
                assert!(
                    (got - want).abs() <= 1e-12 * want.abs().max(1.0),
                    "{name} pad {}: {field} {got} in the log, {want} in summary.json",
                    k + 1
                );
            }
        }
        if name == "a1-mu03" {
            // The held box's squeeze, 2 μ f_n ≥ m g with room to spare.
            assert!(g["pads"][0]["normal_force"].as_f64().unwrap() > 60.0, "{g}");
        }
    }
    // A welded object: none of it.
    let other = scratch("logs", "welded");
    let text = printout(
        &other,
        &["compress-5mm", "--variant", "joint-a1", "--duration", "0.1"],
    );
    assert!(
        !text.contains("\ngrasp: ") && text.contains("foxglove/layout.json"),
        "{text}"
    );
    let bytes = std::fs::read(other.join("compress-5mm/joint-a1.mcap")).unwrap();
    let s = scan(&bytes);
    assert!(!s.topics.contains_key("/grasp/pads"));
    assert!(check(&s, 50, 2).is_empty());
}
