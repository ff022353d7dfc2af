//! A software renderer for environments: frames drawn with tiny-skia, saved
//! as an animated GIF or as a PNG strip of frames.
//!
//! [`Canvas`] takes coordinates as Gymnasium's pygame code does before its
//! final vertical flip: pixels from the bottom-left corner, y up. An
//! environment that can be drawn implements [`Render`]; [`record_episode`]
//! runs one episode with a policy and [`save_frames`] writes the frames.
//!
//! ```
//! use rlcore_harness::render::{Canvas, Rgb};
//!
//! let mut canvas = Canvas::new(60, 40);
//! canvas.clear(Rgb(255, 255, 255));
//! canvas.fill_polygon(&[(10.0, 10.0), (50.0, 10.0), (30.0, 30.0)], Rgb(0, 0, 0));
//! let frame = canvas.frame();
//! // (30, 15) from the bottom is inside the triangle; the top row is not.
//! assert_eq!(frame.pixel(30, 40 - 1 - 15), [0, 0, 0]);
//! assert_eq!(frame.pixel(30, 0), [255, 255, 255]);
//! ```

use std::fs::File;
use std::io::{self, BufWriter};
use std::path::Path;

use tiny_skia::{Color, FillRule, Paint, PathBuilder, Pixmap, PixmapPaint, Stroke, Transform};

use crate::envs::{Action, Env, RandomSource};

/// An opaque colour.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rgb(pub u8, pub u8, pub u8);

/// One rendered frame, opaque RGB, rows from the top.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    width: u32,
    height: u32,
    rgb: Vec<u8>,
}

impl Frame {
    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The pixels, `3 * width * height` bytes, rows from the top.
    pub fn rgb(&self) -> &[u8] {
        &self.rgb
    }

    /// The pixel at column `x`, row `y` from the top; black outside.
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 3] {
        if x >= self.width || y >= self.height {
            return [0, 0, 0];
        }
        let i = 3 * (y as usize * self.width as usize + x as usize);
        [self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]]
    }
}

/// A drawing surface with Gymnasium's coordinates (y up) and an optional
/// horizontal scroll.
pub struct Canvas {
    pixmap: Pixmap,
    scroll_x: f32,
    anti_alias: bool,
}

impl Canvas {
    /// A black canvas; sizes of 0 are taken as 1.
    pub fn new(width: u32, height: u32) -> Canvas {
        let pixmap = Pixmap::new(width.max(1), height.max(1))
            .or_else(|| Pixmap::new(1, 1))
            .unwrap_or_else(|| unreachable!("a 1x1 pixmap always fits"));
        Canvas {
            pixmap,
            scroll_x: 0.0,
            anti_alias: true,
        }
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.pixmap.width()
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.pixmap.height()
    }

    /// Shifts everything drawn after this call left by `x` pixels (a
    /// camera that follows BipedalWalker's hull).
    pub fn set_scroll(&mut self, x: f32) {
        self.scroll_x = x;
    }

    /// Turns anti-aliasing on (the default) or off; off suits tiles that
    /// share edges, such as terrain strips, which would show seams.
    pub fn set_anti_alias(&mut self, on: bool) {
        self.anti_alias = on;
    }

    /// Fills the whole canvas.
    pub fn clear(&mut self, color: Rgb) {
        self.pixmap
            .fill(Color::from_rgba8(color.0, color.1, color.2, 255));
    }

    fn transform(&self) -> Transform {
        // Flip y (pygame.transform.flip(surf, False, True)) and scroll.
        Transform::from_row(
            1.0,
            0.0,
            0.0,
            -1.0,
            -self.scroll_x,
            self.pixmap.height() as f32,
        )
    }

    fn paint(&self, color: Rgb) -> Paint<'static> {
        let mut paint = Paint::default();
        paint.set_color_rgba8(color.0, color.1, color.2, 255);
        paint.anti_alias = self.anti_alias;
        paint
    }

    fn path(points: &[(f32, f32)], close: bool) -> Option<tiny_skia::Path> {
        let (first, rest) = points.split_first()?;
        let mut pb = PathBuilder::new();
        pb.move_to(first.0, first.1);
        for p in rest {
            pb.line_to(p.0, p.1);
        }
        if close {
            pb.close();
        }
        pb.finish()
    }

    /// Fills a polygon; fewer than three points draw nothing.
    pub fn fill_polygon(&mut self, points: &[(f32, f32)], color: Rgb) {
        if points.len() < 3 {
            return;
        }
        if let Some(path) = Self::path(points, true) {
            let t = self.transform();
            self.pixmap
                .fill_path(&path, &self.paint(color), FillRule::Winding, t, None);
        }
    }

    /// Draws a polygon's outline.
    pub fn stroke_polygon(&mut self, points: &[(f32, f32)], color: Rgb, width: f32) {
        if let Some(path) = Self::path(points, true) {
            let stroke = Stroke {
                width,
                ..Stroke::default()
            };
            let t = self.transform();
            self.pixmap
                .stroke_path(&path, &self.paint(color), &stroke, t, None);
        }
    }

    /// Draws a segment.
    pub fn line(&mut self, from: (f32, f32), to: (f32, f32), color: Rgb, width: f32) {
        if let Some(path) = Self::path(&[from, to], false) {
            let stroke = Stroke {
                width,
                ..Stroke::default()
            };
            let t = self.transform();
            self.pixmap
                .stroke_path(&path, &self.paint(color), &stroke, t, None);
        }
    }

    /// Fills a disc.
    pub fn fill_circle(&mut self, center: (f32, f32), radius: f32, color: Rgb) {
        if let Some(path) = PathBuilder::from_circle(center.0, center.1, radius) {
            let t = self.transform();
            self.pixmap
                .fill_path(&path, &self.paint(color), FillRule::Winding, t, None);
        }
    }

    /// A copy of what has been drawn.
    pub fn frame(&self) -> Frame {
        let rgba = self.pixmap.data();
        let mut rgb = Vec::with_capacity(rgba.len() / 4 * 3);
        // Everything drawn is opaque, so premultiplied RGBA is plain RGBA.
        for px in rgba.chunks_exact(4) {
            rgb.extend_from_slice(&px[..3]);
        }
        Frame {
            width: self.pixmap.width(),
            height: self.pixmap.height(),
            rgb,
        }
    }
}

/// An environment that can draw its current state.
pub trait Render {
    /// The frame size Gymnasium's `rgb_array` mode returns.
    fn frame_size(&self) -> (u32, u32);
    /// Draws the current state onto a canvas of [`Render::frame_size`].
    fn draw(&self, canvas: &mut Canvas);

    /// The current state as a frame.
    fn render_frame(&self) -> Frame {
        let (w, h) = self.frame_size();
        let mut canvas = Canvas::new(w, h);
        self.draw(&mut canvas);
        canvas.frame()
    }
}

/// An action that owns its values, for policies that compute them.
#[derive(Clone, Debug, PartialEq)]
pub enum OwnedAction {
    /// An index into a discrete action space.
    Discrete(usize),
    /// A point in a box action space.
    Continuous(Vec<f32>),
}

impl OwnedAction {
    /// Borrowed as an [`Action`] for [`Env::step`].
    pub fn as_action(&self) -> Action<'_> {
        match self {
            OwnedAction::Discrete(a) => Action::Discrete(*a),
            OwnedAction::Continuous(a) => Action::Continuous(a),
        }
    }
}

/// Runs one episode from `reset` until it terminates or is truncated, or
/// for `max_steps` steps, choosing each action with `policy(obs)`; returns
/// the frames (after the reset and after every step) and the return.
pub fn record_episode<E, P>(
    env: &mut E,
    rng: &mut dyn RandomSource,
    max_steps: usize,
    mut policy: P,
) -> (Vec<Frame>, f64)
where
    E: Env + Render + ?Sized,
    P: FnMut(&[f64]) -> OwnedAction,
{
    let mut obs = vec![0.0; env.observation_space().dim()];
    env.reset(rng, &mut obs);
    let mut frames = vec![env.render_frame()];
    let mut total = 0.0;
    for _ in 0..max_steps {
        let action = policy(&obs);
        let r = env.step(action.as_action(), rng, &mut obs);
        total += r.reward;
        frames.push(env.render_frame());
        if r.terminated || r.truncated {
            break;
        }
    }
    (frames, total)
}

/// Writes `frames` to `path`: an animated GIF when the name ends in `.gif`
/// (at `fps` frames per second), otherwise a PNG strip of up to 10
/// evenly spaced frames at half size, five to a row.
pub fn save_frames(frames: &[Frame], path: &Path, fps: u32) -> io::Result<()> {
    if frames.is_empty() {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            "no frames to save",
        ));
    }
    let is_gif = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("gif"));
    if is_gif {
        save_gif(frames, path, fps)
    } else {
        save_png_strip(frames, path, 10)
    }
}

/// The 6x6x6 colour cube: a fixed palette, so that encoding needs no
/// per-frame quantisation search.
fn cube_palette() -> Vec<u8> {
    let mut palette = Vec::with_capacity(216 * 3);
    for r in 0..6u8 {
        for g in 0..6u8 {
            for b in 0..6u8 {
                palette.extend_from_slice(&[r * 51, g * 51, b * 51]);
            }
        }
    }
    palette
}

fn cube_index(px: &[u8]) -> u8 {
    let level = |v: u8| (u16::from(v) + 25) / 51;
    (level(px[0]) * 36 + level(px[1]) * 6 + level(px[2])) as u8
}

/// Writes an animated GIF (looping) with the 6x6x6 colour cube.
pub fn save_gif(frames: &[Frame], path: &Path, fps: u32) -> io::Result<()> {
    let first = frames
        .first()
        .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "no frames to save"))?;
    let (w, h) = (first.width, first.height);
    let too_big = || {
        io::Error::new(
            io::ErrorKind::InvalidInput,
            "frame larger than a GIF allows",
        )
    };
    let w16 = u16::try_from(w).map_err(|_| too_big())?;
    let h16 = u16::try_from(h).map_err(|_| too_big())?;
    let file = BufWriter::new(File::create(path)?);
    let palette = cube_palette();
    let to_io = |e: gif::EncodingError| io::Error::other(e.to_string());
    let mut encoder = gif::Encoder::new(file, w16, h16, &palette).map_err(to_io)?;
    encoder.set_repeat(gif::Repeat::Infinite).map_err(to_io)?;
    // GIF delays are in hundredths of a second.
    let delay = (100 / fps.max(1)).max(2) as u16;
    for f in frames {
        if f.width != w || f.height != h {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                "frames differ in size",
            ));
        }
        let indices: Vec<u8> = f.rgb.chunks_exact(3).map(cube_index).collect();
        let mut frame = gif::Frame::from_indexed_pixels(w16, h16, indices, None);
        frame.delay = delay;
        encoder.write_frame(&frame).map_err(to_io)?;
    }
    Ok(())
}

/// Writes up to `max_frames` evenly spaced frames (always the first and
/// the last) at half size, five to a row, as one PNG.
pub fn save_png_strip(frames: &[Frame], path: &Path, max_frames: usize) -> io::Result<()> {
    let n = frames.len().min(max_frames.max(1));
    if n == 0 {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            "no frames to save",
        ));
    }
    let picks: Vec<&Frame> = (0..n)
        .map(|i| {
            let at = if n == 1 {
                0
            } else {
                i * (frames.len() - 1) / (n - 1)
            };
            &frames[at]
        })
        .collect();
    let (fw, fh) = (picks[0].width.div_ceil(2), picks[0].height.div_ceil(2));
    let columns = n.min(5) as u32;
    let rows = n.div_ceil(5) as u32;
    let gap = 4;
    let width = columns * fw + (columns - 1) * gap;
    let height = rows * fh + (rows - 1) * gap;
    let mut strip = Pixmap::new(width, height)
        .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "strip too large"))?;
    strip.fill(Color::from_rgba8(255, 255, 255, 255));
    for (i, f) in picks.iter().enumerate() {
        let Some(mut tile) = Pixmap::new(f.width, f.height) else {
            continue;
        };
        for (dst, src) in tile
            .data_mut()
            .chunks_exact_mut(4)
            .zip(f.rgb.chunks_exact(3))
        {
            dst.copy_from_slice(&[src[0], src[1], src[2], 255]);
        }
        let (col, row) = (i as u32 % 5, i as u32 / 5);
        let x = (col * (fw + gap)) as f32;
        let y = (row * (fh + gap)) as f32;
        strip.draw_pixmap(
            0,
            0,
            tile.as_ref(),
            &PixmapPaint {
                quality: tiny_skia::FilterQuality::Bilinear,
                ..PixmapPaint::default()
            },
            Transform::from_row(0.5, 0.0, 0.0, 0.5, x, y),
            None,
        );
    }
    strip
        .save_png(path)
        .map_err(|e| io::Error::other(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_colour_cube_keeps_its_own_colours() {
        let palette = cube_palette();
        for (i, px) in palette.chunks_exact(3).enumerate() {
            assert_eq!(cube_index(px) as usize, i);
        }
        assert_eq!(cube_index(&[255, 255, 255]), 215);
        assert_eq!(cube_index(&[24, 26, 0]), 6);
    }

    #[test]
    fn scroll_moves_drawing_left() {
        let mut canvas = Canvas::new(20, 10);
        canvas.clear(Rgb(255, 255, 255));
        canvas.set_scroll(10.0);
        canvas.fill_polygon(
            &[(10.0, 0.0), (20.0, 0.0), (20.0, 10.0), (10.0, 10.0)],
            Rgb(0, 0, 0),
        );
        let f = canvas.frame();
        assert_eq!(f.pixel(5, 5), [0, 0, 0]);
        assert_eq!(f.pixel(15, 5), [255, 255, 255]);
    }
}
