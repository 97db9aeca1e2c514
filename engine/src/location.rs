//! Where a joint sits on the box: a point in 2-D (on a face) or in 3-D (as the study measured its
//! robot lockbox). Only distances between joints are ever compared (docs/model.md §1), so this is
//! the one place that computes them.

use nalgebra::{Point2, Point3};

/// A joint's location: a point on the box's face or in space (any unit).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Location {
    /// A point on a face, `(x, y)`.
    Planar(Point2<f64>),
    /// A point in space, `(x, y, z)`.
    Spatial(Point3<f64>),
}

impl Location {
    /// The planar point `(x, y)`.
    pub fn planar(x: f64, y: f64) -> Location {
        Location::Planar(Point2::new(x, y))
    }

    /// The spatial point `(x, y, z)`.
    pub fn spatial(x: f64, y: f64, z: f64) -> Location {
        Location::Spatial(Point3::new(x, y, z))
    }

    /// A location from two or three coordinates; `None` for any other count.
    pub fn from_coordinates(coordinates: &[f64]) -> Option<Location> {
        match *coordinates {
            [x, y] => Some(Location::planar(x, y)),
            [x, y, z] => Some(Location::spatial(x, y, z)),
            _ => None,
        }
    }

    /// The coordinates, `[x, y]` or `[x, y, z]`.
    pub fn coordinates(&self) -> &[f64] {
        match self {
            Location::Planar(p) => p.coords.as_slice(),
            Location::Spatial(p) => p.coords.as_slice(),
        }
    }

    /// 2 or 3.
    pub fn dimensions(&self) -> usize {
        self.coordinates().len()
    }

    /// The point in space, a planar point lying at `z = 0`.
    pub fn to_spatial(&self) -> Point3<f64> {
        match *self {
            Location::Planar(p) => Point3::new(p.x, p.y, 0.0),
            Location::Spatial(p) => p,
        }
    }

    /// The Euclidean distance `‖p − q‖`. A layout's joints share one dimension; were they mixed,
    /// a planar point would count as lying at `z = 0`.
    pub fn distance(&self, other: &Location) -> f64 {
        match (self, other) {
            (Location::Planar(a), Location::Planar(b)) => nalgebra::distance(a, b),
            _ => nalgebra::distance(&self.to_spatial(), &other.to_spatial()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distances_by_hand() {
        // 3-4-5 in the plane; 2-3-6-7 in space.
        assert_eq!(
            Location::planar(0.0, 0.0).distance(&Location::planar(3.0, 4.0)),
            5.0
        );
        let a = Location::spatial(1.0, 1.0, 1.0);
        assert_eq!(a.distance(&Location::spatial(3.0, 4.0, 7.0)), 7.0);
        assert_eq!(
            Location::planar(3.0, 4.0).distance(&Location::spatial(0.0, 0.0, 12.0)),
            13.0
        );
    }

    #[test]
    fn coordinates_round_trip() {
        for coords in [vec![1.5, -2.0], vec![0.0, 1.0, 2.0]] {
            let loc = Location::from_coordinates(&coords).unwrap();
            assert_eq!(loc.coordinates(), coords.as_slice());
            assert_eq!(loc.dimensions(), coords.len());
        }
        assert_eq!(Location::from_coordinates(&[1.0]), None);
        assert_eq!(Location::from_coordinates(&[1.0, 2.0, 3.0, 4.0]), None);
    }
}
