//! Pictures of episodes: each step's [`Scene`] drawn in three orthographic views side by side
//! (from above: x to the right, y up; from the front: x to the right, z up; from the side: y
//! to the right, z up — where the fingers' opening shows), bodies as filled hulls coloured by
//! role (table tan, gripper dark grey and see-through, object blue, others grey), the goal as
//! a red dot, and a bar along the top that turns green while the step counts as a success.
//! Frames go to an animated GIF or to numbered PNG files.

use std::path::Path;

use gadrl_core::{write_atomic, Role, Scene};
use plotters::prelude::*;

/// One drawn step: the scene and whether the task counted it a success.
#[derive(Debug, Clone)]
pub struct Frame {
    /// The world.
    pub scene: Scene,
    /// The step's success.
    pub success: bool,
}

/// Why frames could not be drawn or written.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// Nothing to draw.
    #[error("no frames to draw")]
    Empty,
    /// The drawing backend failed.
    #[error("drawing: {0}")]
    Draw(String),
    /// Encoding or writing a file failed.
    #[error("writing {path}: {message}")]
    Write {
        /// The file.
        path: String,
        /// What went wrong.
        message: String,
    },
}

/// One view's pixel size.
const VIEW: (u32, u32) = (300, 260);
/// The status bar's height (px).
const BAR: u32 = 8;
/// World margin around what moves (m).
const MARGIN: f32 = 0.12;

fn colour(role: Role) -> RGBColor {
    match role {
        Role::Floor => RGBColor(235, 235, 235),
        Role::Table => RGBColor(196, 164, 120),
        Role::Gripper => RGBColor(70, 74, 82),
        Role::Object => RGBColor(40, 110, 200),
        Role::Other => RGBColor(150, 150, 150),
    }
}

/// A view: which world axes go right and up, and which axis is depth (drawn far to near).
#[derive(Clone, Copy)]
struct Axes {
    right: usize,
    up: usize,
    /// Depth axis and whether larger values are nearer the viewer.
    depth: usize,
    near_is_larger: bool,
}

const TOP: Axes = Axes {
    right: 0,
    up: 1,
    depth: 2,
    near_is_larger: true,
};
const FRONT: Axes = Axes {
    right: 0,
    up: 2,
    depth: 1,
    near_is_larger: false,
};
const SIDE: Axes = Axes {
    right: 1,
    up: 2,
    depth: 0,
    near_is_larger: true,
};
const VIEWS: [Axes; 3] = [TOP, FRONT, SIDE];

/// The world window of a view: what moves (gripper, object, goal, other bodies) over all
/// frames, with a margin, at one scale for both axes.
fn window(frames: &[Frame], axes: Axes) -> ([f32; 2], [f32; 2], f32) {
    let (mut lo, mut hi) = ([f32::INFINITY; 2], [f32::NEG_INFINITY; 2]);
    let mut add = |p: &[f32; 3]| {
        for (k, axis) in [axes.right, axes.up].into_iter().enumerate() {
            lo[k] = lo[k].min(p[axis]);
            hi[k] = hi[k].max(p[axis]);
        }
    };
    for f in frames {
        for b in &f.scene.bodies {
            if !matches!(b.role, Role::Floor | Role::Table) {
                b.points.iter().for_each(&mut add);
            }
        }
        if let Some(g) = &f.scene.goal {
            add(g);
        }
    }
    let (w, h) = (VIEW.0 as f32, (VIEW.1 - BAR) as f32);
    let span = [
        (hi[0] - lo[0]) + 2.0 * MARGIN,
        (hi[1] - lo[1]) + 2.0 * MARGIN,
    ];
    let scale = (w / span[0]).min(h / span[1]);
    let centre = [(lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0];
    (centre, [w, h], scale)
}

/// Andrew's monotone chain: the convex hull of `pts`, counter-clockwise.
fn hull(mut pts: Vec<(i32, i32)>) -> Vec<(i32, i32)> {
    pts.sort_unstable();
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let cross = |o: (i32, i32), a: (i32, i32), b: (i32, i32)| {
        i64::from(a.0 - o.0) * i64::from(b.1 - o.1) - i64::from(a.1 - o.1) * i64::from(b.0 - o.0)
    };
    let mut out: Vec<(i32, i32)> = Vec::with_capacity(2 * pts.len());
    for pass in 0..2 {
        let start = out.len();
        let iter: Box<dyn Iterator<Item = &(i32, i32)>> = if pass == 0 {
            Box::new(pts.iter())
        } else {
            Box::new(pts.iter().rev())
        };
        for &p in iter {
            while out.len() >= start + 2 && cross(out[out.len() - 2], out[out.len() - 1], p) <= 0 {
                out.pop();
            }
            out.push(p);
        }
        out.pop();
    }
    out
}

fn draw_view<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    frame: &Frame,
    axes: Axes,
    (centre, size, scale): ([f32; 2], [f32; 2], f32),
) -> Result<(), RenderError> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| RenderError::Draw(e.to_string());
    area.fill(&WHITE).map_err(err)?;
    let px = |p: &[f32; 3]| {
        let x = size[0] / 2.0 + (p[axes.right] - centre[0]) * scale;
        let y = BAR as f32 + size[1] / 2.0 - (p[axes.up] - centre[1]) * scale;
        (x.round() as i32, y.round() as i32)
    };
    let mut bodies: Vec<_> = frame
        .scene
        .bodies
        .iter()
        .filter(|b| b.role != Role::Floor && !b.points.is_empty())
        .collect();
    // Far to near, so nearer bodies cover farther ones.
    let depth = |b: &&gadrl_core::SceneBody| {
        let d = b.points.iter().map(|p| p[axes.depth]);
        if axes.near_is_larger {
            d.fold(f32::NEG_INFINITY, f32::max)
        } else {
            -d.fold(f32::INFINITY, f32::min)
        }
    };
    bodies.sort_by(|a, b| depth(a).total_cmp(&depth(b)));
    for b in bodies {
        let outline = hull(b.points.iter().map(px).collect());
        let c = colour(b.role);
        // The gripper is see-through so a grasped object stays visible from above.
        let fill = if b.role == Role::Gripper {
            c.mix(0.6).filled()
        } else {
            c.filled()
        };
        area.draw(&Polygon::new(outline.clone(), fill))
            .map_err(err)?;
        let mut closed = outline;
        if let Some(&first) = closed.first() {
            closed.push(first);
        }
        area.draw(&PathElement::new(closed, BLACK.mix(0.5)))
            .map_err(err)?;
    }
    if let Some(g) = &frame.scene.goal {
        area.draw(&Circle::new(px(g), 4, RED.filled()))
            .map_err(err)?;
    }
    let bar = if frame.success {
        RGBColor(60, 170, 80)
    } else {
        RGBColor(200, 200, 200)
    };
    area.draw(&Rectangle::new(
        [(0, 0), (VIEW.0 as i32, BAR as i32)],
        bar.filled(),
    ))
    .map_err(err)?;
    // The view's frame, so side-by-side views stay apart.
    area.draw(&Rectangle::new(
        [(0, 0), (VIEW.0 as i32 - 1, VIEW.1 as i32 - 1)],
        BLACK.mix(0.4),
    ))
    .map_err(err)?;
    Ok(())
}

/// Draws every frame: RGB buffers of `3·300 × 260` pixels, and their width and height.
pub fn draw(frames: &[Frame]) -> Result<(u32, u32, Vec<Vec<u8>>), RenderError> {
    if frames.is_empty() {
        return Err(RenderError::Empty);
    }
    let windows = VIEWS.map(|axes| window(frames, axes));
    let (w, h) = (VIEWS.len() as u32 * VIEW.0, VIEW.1);
    let mut out = Vec::with_capacity(frames.len());
    for frame in frames {
        let mut buf = vec![0u8; (w * h * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
            let panes = root.split_evenly((1, VIEWS.len()));
            for ((pane, axes), win) in panes.iter().zip(VIEWS).zip(windows) {
                draw_view(pane, frame, axes, win)?;
            }
            root.present()
                .map_err(|e| RenderError::Draw(e.to_string()))?;
        }
        out.push(buf);
    }
    Ok((w, h, out))
}

/// Writes `frames` as an animated GIF at `path` (real time: one control step of `dt` seconds
/// per frame), atomically.
pub fn write_gif(path: &Path, frames: &[Frame], dt: f32) -> Result<(), RenderError> {
    let (w, h, images) = draw(frames)?;
    let werr = |e: String| RenderError::Write {
        path: path.display().to_string(),
        message: e,
    };
    let (w16, h16) = (w as u16, h as u16);
    let mut bytes = Vec::new();
    {
        let mut enc =
            gif::Encoder::new(&mut bytes, w16, h16, &[]).map_err(|e| werr(e.to_string()))?;
        enc.set_repeat(gif::Repeat::Infinite)
            .map_err(|e| werr(e.to_string()))?;
        let delay = ((dt * 100.0).round() as u16).max(2);
        for img in &images {
            let mut frame = gif::Frame::from_rgb_speed(w16, h16, img, 10);
            frame.delay = delay;
            enc.write_frame(&frame).map_err(|e| werr(e.to_string()))?;
        }
    }
    write_atomic(path, &bytes).map_err(|e| werr(e.to_string()))
}

/// Writes `frames` as `frame-0000.png`, … into the directory `dir` (created if missing).
pub fn write_pngs(dir: &Path, frames: &[Frame]) -> Result<usize, RenderError> {
    let (w, h, images) = draw(frames)?;
    let werr = |path: &Path, e: String| RenderError::Write {
        path: path.display().to_string(),
        message: e,
    };
    std::fs::create_dir_all(dir).map_err(|e| werr(dir, e.to_string()))?;
    for (i, img) in images.iter().enumerate() {
        let path = dir.join(format!("frame-{i:04}.png"));
        let mut bytes = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut bytes, w, h);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            let mut writer = enc.write_header().map_err(|e| werr(&path, e.to_string()))?;
            writer
                .write_image_data(img)
                .map_err(|e| werr(&path, e.to_string()))?;
        }
        write_atomic(&path, &bytes).map_err(|e| werr(&path, e.to_string()))?;
    }
    Ok(images.len())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hull_of_a_square_with_an_inner_point_is_its_corners() {
        let h = hull(vec![(0, 0), (10, 0), (10, 10), (0, 10), (5, 5), (10, 0)]);
        assert_eq!(h.len(), 4);
        for c in [(0, 0), (10, 0), (10, 10), (0, 10)] {
            assert!(h.contains(&c), "{h:?}");
        }
    }
}
