//! `rlcore-harness replay` end to end: exit status, report and output file.

mod common;

use std::path::PathBuf;
use std::process::{Command, Output};

use rlcore_harness::reference::parse_jsonl;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rlcore-replay-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn replay(input: &PathBuf, output: &PathBuf) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rlcore-harness"))
        .arg("replay")
        .arg("--input")
        .arg(input)
        .arg("--output")
        .arg(output)
        .output()
        .expect("run rlcore-harness")
}

#[test]
fn reference_file_replays_clean_and_output_equals_it() {
    for env_id in ["CartPole-v1", "Acrobot-v1", "MountainCarContinuous-v0"] {
        let input = common::reference_file(env_id);
        let output = scratch(&format!("{env_id}.out.jsonl"));
        let run = replay(&input, &output);
        let stdout = String::from_utf8_lossy(&run.stdout);
        assert_eq!(
            run.status.code(),
            Some(0),
            "{env_id}: {stdout}{}",
            String::from_utf8_lossy(&run.stderr)
        );
        let recorded = common::episodes(env_id);
        let n = recorded.len();
        assert!(
            stdout.contains(&format!("{env_id}: {n}/{n} episodes matched")),
            "{env_id}: {stdout}"
        );
        assert!(
            stdout.contains(&format!("({n} bit-exact")),
            "{env_id}: {stdout}"
        );

        let written = parse_jsonl(&std::fs::read_to_string(&output).unwrap()).unwrap();
        assert_eq!(written.len(), n);
        for ((_, want), (_, got)) in recorded.iter().zip(&written) {
            assert_eq!(got.obs0, want.obs0);
            assert_eq!(got.state0, want.state0);
            assert_eq!(got.steps.len(), want.steps.len());
            for (w, g) in want.steps.iter().zip(&got.steps) {
                assert_eq!(
                    (&g.obs, g.reward, g.terminated, g.truncated),
                    (&w.obs, w.reward, w.terminated, w.truncated)
                );
            }
        }
    }
}

#[test]
fn a_changed_reward_is_a_mismatch_on_its_line() {
    let text = std::fs::read_to_string(common::reference_file("MountainCar-v0")).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    assert!(lines.len() >= 3);
    lines[2] = lines[2].replacen("\"reward\": -1.0", "\"reward\": -1.5", 1);
    let input = scratch("mismatch.jsonl");
    std::fs::write(&input, lines.join("\n")).unwrap();
    let run = replay(&input, &scratch("mismatch.out.jsonl"));
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert_eq!(run.status.code(), Some(1), "{stdout}");
    assert!(stdout.contains("mismatch.jsonl:3 "), "{stdout}");
    assert!(stdout.contains("step 0 reward"), "{stdout}");
    let n = lines.len();
    assert!(
        stdout.contains(&format!("MountainCar-v0: {}/{n} episodes matched", n - 1)),
        "{stdout}"
    );
}

#[test]
fn unreadable_input_names_the_line() {
    let text = std::fs::read_to_string(common::reference_file("Pendulum-v1")).unwrap();
    let first = text.lines().next().unwrap();
    let input = scratch("garbage.jsonl");
    std::fs::write(
        &input,
        format!("{first}\n{{\"env\": \"Pendulum-v1\", \"seed\": \n"),
    )
    .unwrap();
    let run = replay(&input, &scratch("garbage.out.jsonl"));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("garbage.jsonl:2:"), "{stderr}");

    let input = scratch("unknown.jsonl");
    std::fs::write(&input, first.replace("Pendulum-v1", "Pendulum-v9")).unwrap();
    let run = replay(&input, &scratch("unknown.out.jsonl"));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("unknown.jsonl:1:") && stderr.contains("known ids"),
        "{stderr}"
    );

    let run = replay(&scratch("does-not-exist.jsonl"), &scratch("none.out.jsonl"));
    assert_eq!(run.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&run.stderr).contains("cannot read"));
}

#[test]
fn an_action_outside_the_space_is_refused() {
    let text = std::fs::read_to_string(common::reference_file("CartPole-v1")).unwrap();
    let first = text
        .lines()
        .next()
        .unwrap()
        .replacen("\"action\": 0", "\"action\": 7", 1);
    let input = scratch("bad-action.jsonl");
    std::fs::write(&input, first).unwrap();
    let run = replay(&input, &scratch("bad-action.out.jsonl"));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("bad-action.jsonl:1:") && stderr.contains("action"),
        "{stderr}"
    );
}
