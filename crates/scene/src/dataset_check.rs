//! Reading back a dataset folder written by [`crate::write_dataset`] and saying, file by file,
//! what is missing or damaged: the check `artrack score` runs before it trusts a dataset, and
//! that users can run on a folder that was copied, converted or edited by hand.
//!
//! What is checked (the layout is in `scenarios/README.md`):
//! - `dataset_artrack.json` parses, has the `artrack-bop/1` format, and says every frame was
//!   written (`frames_complete == frames`; a failed `generate` leaves fewer);
//! - per camera folder, `scene_camera.json`, `scene_gt.json` and `scene_gt_artrack.json`
//!   parse and each holds exactly the frames `0..frames`;
//! - every frame's `rgb/`, `depth/` and `mask_visib/` PNGs (one mask per `scene_gt` entry)
//!   exist and decode completely at the camera's size and pixel format (a truncated file
//!   fails here). Images are decoded in parallel; the verdict does not depend on the order.
//!
//! Every problem found is reported, not only the first, each with its file.

use crate::bop::{FORMAT, scene_dir};
use rayon::prelude::*;
use serde::Deserialize;
use serde_json::Value;
use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};

/// One thing wrong with a dataset, and the file it is in.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DatasetProblem {
    /// The file (or folder).
    pub path: PathBuf,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for DatasetProblem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.path.display(), self.message)
    }
}

/// Everything wrong with a dataset folder.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DatasetDamage {
    /// The dataset folder.
    pub dir: PathBuf,
    /// The problems, in file order.
    pub problems: Vec<DatasetProblem>,
}

/// Problems listed in a damage message before "and N more".
const LISTED_PROBLEMS: usize = 10;

impl fmt::Display for DatasetDamage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let n = self.problems.len();
        write!(
            f,
            "dataset {} is damaged ({n} problem(s)); regenerate it with `artrack generate` or restore the files:",
            self.dir.display()
        )?;
        for p in self.problems.iter().take(LISTED_PROBLEMS) {
            write!(f, "\n  {p}")?;
        }
        if n > LISTED_PROBLEMS {
            write!(f, "\n  ... and {} more", n - LISTED_PROBLEMS)?;
        }
        Ok(())
    }
}

impl std::error::Error for DatasetDamage {}

/// A dataset that passed the check.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CheckedDataset {
    /// Frames per camera.
    pub frames: usize,
    /// Camera folders.
    pub cameras: usize,
    /// Image files decoded.
    pub images: usize,
}

#[derive(Deserialize)]
struct Header {
    format: String,
    frames: usize,
    /// Written since interrupted datasets are recorded; older ones wrote every frame or none.
    #[serde(default)]
    frames_complete: Option<usize>,
    cameras: Vec<HeaderCamera>,
}

#[derive(Deserialize)]
struct HeaderCamera {
    scene_folder: String,
}

#[derive(Deserialize)]
struct CameraSize {
    width: usize,
    height: usize,
}

/// Checks the dataset in `dir` (see the module docs).
pub fn check_dataset(dir: impl AsRef<Path>) -> Result<CheckedDataset, DatasetDamage> {
    let dir = dir.as_ref();
    let mut problems = Vec::new();
    let damage = |problems| DatasetDamage {
        dir: dir.to_path_buf(),
        problems,
    };
    let header_path = dir.join("dataset_artrack.json");
    let Some(header) = read::<Header>(&header_path, &mut problems) else {
        return Err(damage(problems));
    };
    if header.format != FORMAT {
        problems.push(problem(
            &header_path,
            format!("format `{}` is not `{FORMAT}`", header.format),
        ));
    }
    let complete = header.frames_complete.unwrap_or(header.frames);
    if complete != header.frames {
        problems.push(problem(
            &header_path,
            format!(
                "only {complete} of {} frames were written (generate stopped early)",
                header.frames
            ),
        ));
    }
    let mut images = Vec::new();
    for (c, camera) in header.cameras.iter().enumerate() {
        let folder = dir.join(&camera.scene_folder);
        if folder != scene_dir(dir, c) {
            problems.push(problem(
                &header_path,
                format!(
                    "camera {c} names folder `{}`; the layout expects `{c:06}`",
                    camera.scene_folder
                ),
            ));
        }
        images.extend(camera_images(&folder, header.frames, &mut problems));
    }
    let mut image_problems: Vec<DatasetProblem> = images
        .par_iter()
        .filter_map(|image| image.check().err())
        .collect();
    image_problems.sort_by(|a, b| a.path.cmp(&b.path));
    problems.extend(image_problems);
    if problems.is_empty() {
        Ok(CheckedDataset {
            frames: header.frames,
            cameras: header.cameras.len(),
            images: images.len(),
        })
    } else {
        Err(damage(problems))
    }
}

fn problem(path: &Path, message: String) -> DatasetProblem {
    DatasetProblem {
        path: path.to_path_buf(),
        message,
    }
}

fn read<T: serde::de::DeserializeOwned>(
    path: &Path,
    problems: &mut Vec<DatasetProblem>,
) -> Option<T> {
    let parsed = std::fs::read_to_string(path)
        .map_err(|e| e.to_string())
        .and_then(|text| serde_json::from_str(&text).map_err(|e| e.to_string()));
    parsed.map_err(|m| problems.push(problem(path, m))).ok()
}

/// The frame-keyed files of one camera folder, checked against `0..frames`; returns the
/// images the frames need.
fn camera_images(
    folder: &Path,
    frames: usize,
    problems: &mut Vec<DatasetProblem>,
) -> Vec<ImageFile> {
    let camera_path = folder.join("scene_camera.json");
    let cameras = read::<BTreeMap<String, CameraSize>>(&camera_path, problems);
    let gt_path = folder.join("scene_gt.json");
    let gt = read::<BTreeMap<String, Vec<Value>>>(&gt_path, problems);
    let artrack_path = folder.join("scene_gt_artrack.json");
    let artrack = read::<BTreeMap<String, Value>>(&artrack_path, problems);
    for (path, keys) in [
        (&camera_path, cameras.as_ref().map(frame_keys)),
        (&gt_path, gt.as_ref().map(frame_keys)),
        (&artrack_path, artrack.as_ref().map(frame_keys)),
    ] {
        if let Some(Err(message)) = keys.map(|k| same_frames(&k, frames)) {
            problems.push(problem(path, message));
        }
    }
    let (Some(cameras), Some(gt)) = (cameras, gt) else {
        return Vec::new();
    };
    let Some(size) = cameras.values().next() else {
        return Vec::new();
    };
    let size = (size.width, size.height);
    let mut images = Vec::new();
    for f in 0..frames {
        let name = format!("{f:06}.png");
        images.push(ImageFile::new(
            folder.join("rgb").join(&name),
            size,
            Pixel::Rgb8,
        ));
        images.push(ImageFile::new(
            folder.join("depth").join(&name),
            size,
            Pixel::Grey16,
        ));
        let masks = gt.get(&f.to_string()).map_or(0, Vec::len);
        for m in 0..masks {
            let mask = folder.join("mask_visib").join(format!("{f:06}_{m:06}.png"));
            images.push(ImageFile::new(mask, size, Pixel::Grey8));
        }
    }
    images
}

fn frame_keys<V>(map: &BTreeMap<String, V>) -> Vec<String> {
    map.keys().cloned().collect()
}

/// `Ok` when `keys` are exactly the frame numbers `0..frames`.
fn same_frames(keys: &[String], frames: usize) -> Result<(), String> {
    let mut numbers = Vec::with_capacity(keys.len());
    for k in keys {
        numbers.push(
            k.parse::<usize>()
                .map_err(|_| format!("frame key `{k}` is not a frame number"))?,
        );
    }
    numbers.sort_unstable();
    let missing: Vec<usize> = (0..frames)
        .filter(|f| numbers.binary_search(f).is_err())
        .collect();
    let extra: Vec<usize> = numbers.iter().copied().filter(|&f| f >= frames).collect();
    match (missing.first(), extra.first()) {
        (None, None) => Ok(()),
        (Some(first), _) => Err(format!(
            "holds {} frame(s) but the dataset has {frames}: {} missing (first: {first})",
            numbers.len(),
            missing.len()
        )),
        (None, Some(first)) => Err(format!(
            "holds {} frame(s) but the dataset has {frames}: frame {first} is beyond the last",
            numbers.len()
        )),
    }
}

#[derive(Clone, Copy, Debug)]
enum Pixel {
    Rgb8,
    Grey16,
    Grey8,
}

#[derive(Clone, Debug)]
struct ImageFile {
    path: PathBuf,
    size: (usize, usize),
    pixel: Pixel,
}

impl ImageFile {
    fn new(path: PathBuf, size: (usize, usize), pixel: Pixel) -> Self {
        Self { path, size, pixel }
    }

    /// Decodes the whole file at the expected size and format.
    fn check(&self) -> Result<(), DatasetProblem> {
        use vision::io::read_png_sized as read;
        let (w, h) = self.size;
        let result = match self.pixel {
            Pixel::Rgb8 => read::<[u8; 3]>(&self.path, w, h).map(drop),
            Pixel::Grey16 => read::<u16>(&self.path, w, h).map(drop),
            Pixel::Grey8 => read::<u8>(&self.path, w, h).map(drop),
        };
        result.map_err(|e| problem(&self.path, without_path(&e.to_string(), &self.path)))
    }
}

/// The reader's message without the file name it starts with (the problem names the file).
fn without_path(message: &str, path: &Path) -> String {
    let shown = path.display().to_string();
    message
        .strip_prefix(&shown)
        .map(|m| m.trim_start_matches([':', ' ']).to_string())
        .unwrap_or_else(|| message.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_keys_must_be_exactly_the_frames() {
        let keys = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        assert_eq!(same_frames(&keys(&["0", "1", "2"]), 3), Ok(()));
        assert_eq!(
            same_frames(&keys(&["0", "2"]), 3),
            Err("holds 2 frame(s) but the dataset has 3: 1 missing (first: 1)".into())
        );
        assert!(
            same_frames(&keys(&["0", "1", "2", "3"]), 3)
                .is_err_and(|m| m.contains("frame 3 is beyond the last"))
        );
        assert!(same_frames(&keys(&["zero"]), 1).is_err_and(|m| m.contains("`zero`")));
    }

    #[test]
    fn the_damage_message_lists_ten_problems_then_counts() {
        let problems = (0..12)
            .map(|i| problem(Path::new(&format!("f{i}")), "bad".into()))
            .collect();
        let damage = DatasetDamage {
            dir: "d".into(),
            problems,
        };
        let text = damage.to_string();
        assert!(text.contains("(12 problem(s))") && text.contains("f9: bad"));
        assert!(!text.contains("f10: bad") && text.ends_with("... and 2 more"));
    }
}
