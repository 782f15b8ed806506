//! `gadrl render`: an episode drawn into a GIF or PNG frames, by the expert or a saved agent;
//! tasks without a world and agents that do not fit are bad input (exit 2, nothing written).

use std::process::{Command, Output};

fn gadrl(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_gadrl"))
        .args(args)
        .output()
        .unwrap()
}

fn gif_frames(path: &std::path::Path) -> (u16, u16, Vec<Vec<u8>>) {
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut decoder = options
        .read_info(std::fs::File::open(path).unwrap())
        .unwrap();
    let (w, h) = (decoder.width(), decoder.height());
    let mut frames = Vec::new();
    while let Some(f) = decoder.read_next_frame().unwrap() {
        frames.push(f.buffer.to_vec());
    }
    (w, h, frames)
}

#[test]
fn the_expert_pushing_the_block_becomes_a_gif_and_png_frames() {
    let dir = tempfile::tempdir().unwrap();
    let gif = dir.path().join("push.gif");
    let o = gadrl(&[
        "render",
        "--task",
        "rapier.fetch_push",
        "--seed",
        "3",
        "--out",
        gif.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (w, h, frames) = gif_frames(&gif);
    assert_eq!((w, h, frames.len()), (900, 260, 51));
    // The block moves to the goal: the last picture is not the first.
    assert_ne!(frames[0], frames[50]);
    // The expert succeeds at the end: the status bar's top-left pixel is green.
    let last = &frames[50];
    assert!(last[1] > last[0] && last[1] > last[2], "{:?}", &last[..4]);

    let pngs = dir.path().join("frames");
    let o = gadrl(&[
        "render",
        "--task",
        "rapier.door_reach",
        "--out",
        pngs.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let n = std::fs::read_dir(&pngs).unwrap().count();
    assert_eq!(n, 51);
    let png = png::Decoder::new(std::fs::File::open(pngs.join("frame-0050.png")).unwrap());
    let info = png.read_info().unwrap().info().clone();
    assert_eq!((info.width, info.height), (900, 260));
}

#[test]
fn a_saved_agent_acts_and_one_that_does_not_fit_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let o = gadrl(&[
        "train",
        "--task",
        "rapier.fetch_reach",
        "--agent",
        "ddpg_her",
        "--set",
        "hidden=[16]",
        "--set",
        "n_batches=2",
        "--max-epochs",
        "1",
        "--out",
        out,
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let agent = dir
        .path()
        .join("ddpg_her/rapier.fetch_reach/seed-0/agent.json");
    let gif = dir.path().join("reach.gif");
    let agent_s = agent.to_str().unwrap();
    let o = gadrl(&[
        "render",
        "--task",
        "rapier.fetch_reach",
        "--agent-file",
        agent_s,
        "--out",
        gif.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("the saved agent"));

    // A Reach agent (10 observation values) on Push (25): refused before drawing.
    let refused = dir.path().join("push.gif");
    let o = gadrl(&[
        "render",
        "--task",
        "rapier.fetch_push",
        "--agent-file",
        agent_s,
        "--out",
        refused.to_str().unwrap(),
    ]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(!refused.exists());

    // A saved agent whose type was changed (a DDPG+HER file claiming to be A2C): the error
    // names the type it claims, not only a field it does not know.
    let text = std::fs::read_to_string(&agent).unwrap();
    let mut saved: serde_json::Value = serde_json::from_str(&text).unwrap();
    saved["agent_type"] = serde_json::Value::from("a2c");
    let other = dir.path().join("other.json");
    std::fs::write(&other, saved.to_string()).unwrap();
    let o = gadrl(&[
        "render",
        "--task",
        "rapier.fetch_reach",
        "--agent-file",
        other.to_str().unwrap(),
        "--out",
        refused.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("not that of a `a2c` agent"), "{err}");
}

#[test]
fn a_task_without_a_world_is_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let gif = dir.path().join("x.gif");
    let o = gadrl(&[
        "render",
        "--task",
        "point_reach",
        "--out",
        gif.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no physical world"));
    assert!(!gif.exists());
    let o = gadrl(&[
        "render",
        "--task",
        "rapier.nope",
        "--out",
        gif.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
}

/// An `--out` that cannot be written (its directory missing) is refused before a frame is
/// rendered: exit 2 naming `--out`, at once.
#[test]
fn an_unwritable_out_is_refused_before_rendering() {
    let dir = tempfile::tempdir().unwrap();
    let gif = dir.path().join("no/such/dir/x.gif");
    let o = gadrl(&[
        "render",
        "--task",
        "rapier.fetch_push",
        "--out",
        gif.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    // The path given is named, not only the directory the probe failed in.
    assert!(
        err.contains("--out")
            && err.contains("cannot write")
            && err.contains(gif.to_str().unwrap()),
        "{err}"
    );
}
