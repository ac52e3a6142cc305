//! Connected-component labelling with per-component area, bounding box and centroid.
//!
//! Works on any image whose pixels can be compared: a [`Mask`] (components of `true` pixels,
//! e.g. skin blobs for CPMC) or a label image (components of equal link id). Two neighbouring
//! pixels belong to one component when they hold the same non-background value; neighbours
//! are 4- or 8-connected ([`Connectivity`]).
//!
//! Labels are 1, 2, ... in the raster order (top to bottom, left to right) of each component's
//! first pixel, so the result is deterministic; label 0 is the background. Centroids are means
//! of pixel-centre coordinates (pixel centres at integers).

use crate::image::{Image, Mask, Rect};

/// Which neighbours are connected.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Connectivity {
    /// Left, right, up, down.
    Four,
    /// The four of [`Connectivity::Four`] and the diagonals.
    #[default]
    Eight,
}

impl Connectivity {
    /// Neighbour offsets (dx, dy).
    fn offsets(self) -> &'static [(i64, i64)] {
        const FOUR: [(i64, i64); 4] = [(1, 0), (-1, 0), (0, 1), (0, -1)];
        const EIGHT: [(i64, i64); 8] = [
            (1, 0),
            (-1, 0),
            (0, 1),
            (0, -1),
            (1, 1),
            (-1, 1),
            (1, -1),
            (-1, -1),
        ];
        match self {
            Self::Four => &FOUR,
            Self::Eight => &EIGHT,
        }
    }
}

/// Statistics of one component.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Component {
    /// Its label in [`Components::labels`] (1-based).
    pub label: u32,
    /// Number of pixels.
    pub area: usize,
    /// Smallest rectangle holding every pixel.
    pub bbox: Rect,
    /// Mean pixel position (x, y), pixels.
    pub centroid: [f64; 2],
    /// Its first pixel in raster order (read the source value there).
    pub first_pixel: (usize, usize),
}

/// The labelling of an image.
#[derive(Clone, Debug, PartialEq)]
pub struct Components {
    labels: Image<u32>,
    components: Vec<Component>,
}

impl Components {
    /// Label of every pixel: 0 for background, otherwise the component's label.
    pub fn labels(&self) -> &Image<u32> {
        &self.labels
    }

    /// Every component, ordered by label.
    pub fn components(&self) -> &[Component] {
        &self.components
    }

    /// Number of components.
    pub fn len(&self) -> usize {
        self.components.len()
    }

    /// Whether there is no component.
    pub fn is_empty(&self) -> bool {
        self.components.is_empty()
    }

    /// The component with `label`, if any.
    pub fn get(&self, label: u32) -> Option<&Component> {
        let index = usize::try_from(label).ok()?.checked_sub(1)?;
        self.components.get(index)
    }

    /// The component of largest area (the first such one on ties).
    pub fn largest(&self) -> Option<&Component> {
        self.components.iter().rev().max_by_key(|c| c.area)
    }

    /// Components sorted by decreasing area (ties by label).
    pub fn by_area(&self) -> Vec<&Component> {
        let mut sorted: Vec<&Component> = self.components.iter().collect();
        sorted.sort_by_key(|c| (std::cmp::Reverse(c.area), c.label));
        sorted
    }

    /// The pixels of component `label` as a mask.
    pub fn mask_of(&self, label: u32) -> Mask {
        self.labels.map(|&l| l == label && label != 0)
    }
}

/// Labels the components of pixels equal to one another and different from `background`.
///
/// # Panics
/// If the image has `u32::MAX` pixels or more (labels are `u32`).
pub fn label_components<T: PartialEq>(
    image: &Image<T>,
    background: &T,
    connectivity: Connectivity,
) -> Components {
    let (width, height) = image.size();
    assert!(
        width * height < u32::MAX as usize,
        "image too large for u32 labels"
    );
    let mut labels = Image::new(width, height, 0u32);
    let mut components = Vec::new();
    let mut stack = Vec::new();
    for y in 0..height {
        for x in 0..width {
            if *labels.at(x, y) != 0 || image.at(x, y) == background {
                continue;
            }
            let label = components.len() as u32 + 1; // fewer components than pixels
            components.push(flood_fill(
                image,
                (x, y),
                label,
                connectivity,
                &mut labels,
                &mut stack,
            ));
        }
    }
    Components { labels, components }
}

/// Labels the components of `true` pixels of a mask.
pub fn label_mask(mask: &Mask, connectivity: Connectivity) -> Components {
    label_components(mask, &false, connectivity)
}

/// Gives `label` to every pixel connected to `seed` with its value; returns their statistics.
fn flood_fill<T: PartialEq>(
    image: &Image<T>,
    seed: (usize, usize),
    label: u32,
    connectivity: Connectivity,
    labels: &mut Image<u32>,
    stack: &mut Vec<(usize, usize)>,
) -> Component {
    let value = image.at(seed.0, seed.1);
    let mut stats = Accumulator::new(seed);
    *labels.at_mut(seed.0, seed.1) = label;
    stack.clear();
    stack.push(seed);
    while let Some((x, y)) = stack.pop() {
        stats.add(x, y);
        for &(dx, dy) in connectivity.offsets() {
            let (nx, ny) = (x as i64 + dx, y as i64 + dy);
            if image.get(nx, ny) == Some(value) {
                let (nx, ny) = (nx as usize, ny as usize);
                if *labels.at(nx, ny) == 0 {
                    *labels.at_mut(nx, ny) = label;
                    stack.push((nx, ny));
                }
            }
        }
    }
    stats.finish(label, seed)
}

/// Running sums for [`Component`].
struct Accumulator {
    area: usize,
    sum: [u64; 2],
    min: (usize, usize),
    max: (usize, usize),
}

impl Accumulator {
    fn new(seed: (usize, usize)) -> Self {
        Self {
            area: 0,
            sum: [0; 2],
            min: seed,
            max: seed,
        }
    }

    fn add(&mut self, x: usize, y: usize) {
        self.area += 1;
        self.sum[0] += x as u64;
        self.sum[1] += y as u64;
        self.min = (self.min.0.min(x), self.min.1.min(y));
        self.max = (self.max.0.max(x), self.max.1.max(y));
    }

    fn finish(self, label: u32, first_pixel: (usize, usize)) -> Component {
        let area = self.area as f64;
        Component {
            label,
            area: self.area,
            bbox: Rect::from_corners(self.min, self.max),
            centroid: [self.sum[0] as f64 / area, self.sum[1] as f64 / area],
            first_pixel,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn mask_from_rows(rows: &[&str]) -> Mask {
        Mask::from_fn(rows[0].len(), rows.len(), |x, y| {
            rows[y].as_bytes()[x] == b'#'
        })
    }

    #[test]
    fn diagonal_touch_joins_only_with_eight_connectivity() {
        let mask = mask_from_rows(&["##..", "##..", "..#.", "...#"]);
        assert_eq!(label_mask(&mask, Connectivity::Eight).len(), 1);
        let four = label_mask(&mask, Connectivity::Four);
        assert_eq!(four.len(), 3);
        let square = four.get(1).expect("first component");
        assert_eq!(
            (square.area, square.bbox, square.centroid),
            (4, Rect::new(0, 0, 2, 2), [0.5, 0.5])
        );
        assert_eq!(four.get(3).map(|c| c.first_pixel), Some((3, 3)));
        assert_eq!(four.get(0), None);
        assert_eq!(four.get(4), None);
    }

    #[test]
    fn labels_are_in_raster_order_and_statistics_are_right() {
        let mask = mask_from_rows(&["...###", "#.....", "#..#..", "#..#.."]);
        let c = label_mask(&mask, Connectivity::Four);
        assert_eq!(c.len(), 3);
        let firsts: Vec<_> = c.components().iter().map(|c| c.first_pixel).collect();
        assert_eq!(firsts, vec![(3, 0), (0, 1), (3, 2)]);
        assert_eq!(
            c.get(2).map(|c| (c.area, c.bbox, c.centroid)),
            Some((3, Rect::new(0, 1, 1, 3), [0.0, 2.0]))
        );
        assert_eq!(
            c.largest().map(|c| c.label),
            Some(1),
            "ties go to the first label"
        );
        assert_eq!(
            c.by_area().iter().map(|c| c.label).collect::<Vec<_>>(),
            vec![1, 2, 3]
        );
        assert_eq!(
            c.mask_of(3),
            mask_from_rows(&["......", "......", "...#..", "...#.."])
        );
        assert_eq!(*c.labels().at(4, 0), 1);
        assert_eq!(*c.labels().at(1, 1), 0);
    }

    #[test]
    fn label_images_split_on_value_changes() {
        let labels = Image::from_vec(4, 1, vec![0u16, 3, 3, 5]).expect("4 pixels");
        let c = label_components(&labels, &0, Connectivity::Four);
        assert_eq!(c.len(), 2);
        assert_eq!(
            c.components().iter().map(|c| c.area).collect::<Vec<_>>(),
            vec![2, 1]
        );
    }

    proptest! {
        #[test]
        fn areas_partition_the_foreground_and_neighbours_share_labels(
            w in 1usize..12, h in 1usize..12, bits in prop::collection::vec(any::<bool>(), 144), eight in any::<bool>(),
        ) {
            let mask = Mask::from_fn(w, h, |x, y| bits[y * 12 + x]);
            let connectivity = if eight { Connectivity::Eight } else { Connectivity::Four };
            let c = label_mask(&mask, connectivity);
            let foreground = mask.as_slice().iter().filter(|&&b| b).count();
            prop_assert_eq!(c.components().iter().map(|c| c.area).sum::<usize>(), foreground);
            for y in 0..h {
                for x in 0..w {
                    let label = *c.labels().at(x, y);
                    prop_assert_eq!(label != 0, *mask.at(x, y));
                    if label == 0 { continue; }
                    let component = c.get(label).expect("label has a component");
                    prop_assert!(component.bbox.contains(x, y));
                    for &(dx, dy) in connectivity.offsets() {
                        let (nx, ny) = (x as i64 + dx, y as i64 + dy);
                        if mask.get(nx, ny) == Some(&true) {
                            prop_assert_eq!(*c.labels().at(nx as usize, ny as usize), label);
                        }
                    }
                }
            }
        }
    }
}
