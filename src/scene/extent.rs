//! The box an object occupies in its own frame: what triplanar displacement centres and scales
//! its blend weights by ([`super::Projection::Triplanar`]). A box that is too large only
//! blends the three projections elsewhere; the distance bound holds for any box.

use glam::DVec3;

use super::{CsgOp, Object, Shape};

/// An axis-aligned box, `lo` ≤ `hi` on every axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LocalBox {
    pub lo: DVec3,
    pub hi: DVec3,
}

impl LocalBox {
    fn around(center: DVec3, half: DVec3) -> Self {
        LocalBox {
            lo: center - half,
            hi: center + half,
        }
    }

    pub fn center(&self) -> DVec3 {
        0.5 * (self.lo + self.hi)
    }

    pub fn half(&self) -> DVec3 {
        0.5 * (self.hi - self.lo)
    }

    fn grown(self, by: f64) -> Self {
        LocalBox::around(self.center(), self.half() + DVec3::splat(by))
    }

    /// The smallest box holding both.
    pub fn hull(self, o: Self) -> Self {
        LocalBox {
            lo: self.lo.min(o.lo),
            hi: self.hi.max(o.hi),
        }
    }

    /// The common part, or the first box where they do not meet.
    fn meet(self, o: Self) -> Self {
        let (lo, hi) = (self.lo.max(o.lo), self.hi.min(o.hi));
        if lo.cmple(hi).all() {
            LocalBox { lo, hi }
        } else {
            self
        }
    }
}

impl Shape {
    /// The box of the shape in its local frame; `None` for an unbounded one (a plane, a union
    /// holding one).
    pub fn local_box(&self) -> Option<LocalBox> {
        let v = DVec3::splat;
        Some(match self {
            Shape::Plane { .. } => return None,
            Shape::Sphere { center, radius } => LocalBox::around(*center, v(radius.get())),
            Shape::Box {
                center,
                half_extents,
            }
            | Shape::RoundBox {
                center,
                half_extents,
                ..
            } => LocalBox::around(*center, half_extents.get()),
            Shape::Torus {
                center,
                major_radius,
                minor_radius,
            } => {
                let (big, small) = (major_radius.get(), minor_radius.get());
                LocalBox::around(*center, DVec3::new(big + small, small, big + small))
            }
            Shape::Capsule { a, b, radius } => LocalBox {
                lo: a.min(*b) - v(radius.get()),
                hi: a.max(*b) + v(radius.get()),
            },
            Shape::Cylinder {
                center,
                radius,
                height,
            } => LocalBox::around(
                *center,
                DVec3::new(radius.get(), 0.5 * height.get(), radius.get()),
            ),
            Shape::Cone {
                center,
                height,
                radius_bottom,
                radius_top,
            } => {
                let r = radius_bottom.max(*radius_top);
                LocalBox::around(*center, DVec3::new(r, 0.5 * height.get(), r))
            }
            Shape::Heightfield(hf) => LocalBox {
                lo: DVec3::new(
                    -0.5 * hf.size[0].get(),
                    -hf.depth.get(),
                    -0.5 * hf.size[1].get(),
                ),
                hi: DVec3::new(
                    0.5 * hf.size[0].get(),
                    hf.height.get(),
                    0.5 * hf.size[1].get(),
                ),
            },
            Shape::Csg { op, children, k } => {
                let mut boxes = children.iter().map(Object::box_in_parent);
                let first = boxes.next()??;
                let combined = match op {
                    CsgOp::Union => boxes.try_fold(first, |b, c| Some(b.hull(c?)))?,
                    CsgOp::Intersection => boxes.flatten().fold(first, LocalBox::meet),
                    CsgOp::Difference => first,
                };
                // A smooth blend fills in by at most k/4 (the quadratic smooth minimum).
                combined.grown(k.map_or(0.0, |k| 0.25 * k.get()))
            }
        })
    }
}

impl Shape {
    /// The shape's thinnest extent in its local frame: a ball's or a capsule's diameter, a box's
    /// least side, a torus's tube, a cylinder's or cone's least of width and height; the least
    /// of a CSG's children (a difference may leave thinner walls, which this does not see).
    /// `None` for a plane or a height field, which have no thickness to resolve.
    fn thinnest(&self) -> Option<f64> {
        Some(match self {
            Shape::Plane { .. } | Shape::Heightfield(_) => return None,
            Shape::Sphere { radius, .. } | Shape::Capsule { radius, .. } => 2.0 * radius.get(),
            Shape::Box { half_extents, .. } | Shape::RoundBox { half_extents, .. } => {
                2.0 * half_extents.get().min_element()
            }
            Shape::Torus { minor_radius, .. } => 2.0 * minor_radius.get(),
            Shape::Cylinder { radius, height, .. } => (2.0 * radius.get()).min(height.get()),
            Shape::Cone {
                height,
                radius_bottom,
                radius_top,
                ..
            } => (2.0 * radius_bottom.max(*radius_top)).min(height.get()),
            Shape::Csg { children, .. } => {
                return children
                    .iter()
                    .filter_map(Object::thinnest)
                    .reduce(f64::min);
            }
        })
    }
}

impl Object {
    /// The thinnest feature of the object in its parent's units: its shape's (grown by
    /// `round`, or the wall of `shell` where that is thinner), scaled. The refined pipe model
    /// ties its leaves to the least of these over a scene (`contract::pipe_leaf_half`).
    pub fn thinnest(&self) -> Option<f64> {
        let mut t = self.shape.thinnest()? + 2.0 * self.round.map_or(0.0, |r| r.get());
        if let Some(shell) = self.shell {
            t = t.min(2.0 * shell.get());
        }
        Some(t * self.transform.scale.get())
    }

    /// The box of the object's local distance, where its displacement is read: its shape's,
    /// grown by `round` and `shell`.
    pub fn local_box(&self) -> Option<LocalBox> {
        let grow = self.round.map_or(0.0, |r| r.get()) + self.shell.map_or(0.0, |t| t.get());
        Some(self.shape.local_box()?.grown(grow))
    }

    /// The object's box in its parent's frame (at time 0): its shape's, grown by the
    /// modifiers and the repeated copies, moved by its transform.
    pub fn box_in_parent(&self) -> Option<LocalBox> {
        let mut b = self.local_box()?;
        b = b.grown(self.displace.as_ref().map_or(0.0, |d| d.amplitude.get()));
        if let Some(r) = &self.repeat {
            let copies = DVec3::new(
                f64::from(r.count[0] - 1),
                f64::from(r.count[1] - 1),
                f64::from(r.count[2] - 1),
            );
            b = LocalBox::around(b.center(), b.half() + 0.5 * r.period.get() * copies);
        }
        let t = &self.transform;
        let s = t.scale.get();
        // The rows of the inverse rotation are the columns of the rotation.
        let [c0, c1, c2] = t.inverse_rotation_rows;
        let rotate = |v: DVec3| c0 * v.x + c1 * v.y + c2 * v.z;
        let half = b.half();
        let half = s
            * (rotate(DVec3::X * half.x).abs()
                + rotate(DVec3::Y * half.y).abs()
                + rotate(DVec3::Z * half.z).abs());
        Some(LocalBox::around(t.translate + s * rotate(b.center()), half))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn objects(text: &str) -> Vec<Object> {
        let camera = "[camera]\nposition = [0.0, 1.0, 3.0]\nlook_at = [0.0, 0.0, 0.0]\n";
        crate::scene::parse("box.toml", &format!("{camera}{text}"))
            .unwrap()
            .objects
    }

    /// A box turned 90° about y swaps its x and z extents; a scaled one doubles; a plane has
    /// none.
    #[test]
    fn boxes_follow_the_transform() {
        let o = objects(
            "[[object]]\ntype = \"box\"\ncenter = [0.0, 0.0, 0.0]\nhalf_extents = [0.3, 0.1, 0.2]\n\
             rotate = [0.0, 90.0, 0.0]\ntranslate = [1.0, 0.0, 0.0]\nscale = 2.0\n\
             [[object]]\ntype = \"plane\"\nnormal = [0.0, 1.0, 0.0]\n",
        );
        let b = o[0].box_in_parent().unwrap();
        assert!((b.center() - DVec3::new(1.0, 0.0, 0.0)).length() < 1e-12);
        assert!((b.half() - DVec3::new(0.4, 0.2, 0.6)).length() < 1e-12);
        assert_eq!(o[1].box_in_parent(), None);
    }
}
