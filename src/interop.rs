//! `mint` conversions (feature `mint`): the ecosystem's interop types, so a user on another
//! `nalgebra` (or on `glam`, `cgmath`, …) can pass and read values without matching this crate's
//! public `nalgebra` version (0.35). Vectors and matrices convert through nalgebra's own
//! `convert-mint` impls (`Vector3<T>` ↔ `mint::Vector3<T>`, `Matrix3<T>` ↔
//! `mint::ColumnMatrix3<T>`), which the feature enables; this file adds the crate's own types.
//!
//! ```
//! use attitude::so3::Quaternion;
//! let q = Quaternion::new(1.0f32, 0.0, 0.0, 0.0);
//! let m: mint::Quaternion<f32> = q.into();
//! assert_eq!((m.s, m.v.x), (1.0, 0.0));
//! assert_eq!(Quaternion::from(m), q);
//! ```

use crate::so3::{Euler, Quaternion};

/// Scalar first in this crate (`w`), `s` in `mint`: the same quaternion.
impl<T> From<Quaternion<T>> for mint::Quaternion<T> {
    fn from(q: Quaternion<T>) -> Self {
        mint::Quaternion {
            s: q.w,
            v: mint::Vector3 {
                x: q.x,
                y: q.y,
                z: q.z,
            },
        }
    }
}

impl<T> From<mint::Quaternion<T>> for Quaternion<T> {
    fn from(q: mint::Quaternion<T>) -> Self {
        Quaternion {
            w: q.s,
            x: q.v.x,
            y: q.v.y,
            z: q.v.z,
        }
    }
}

/// 3-2-1 angles as `mint`'s Euler angles `(a, b, c) = (roll, pitch, yaw)` in the extrinsic
/// x-y-z order, which is the same rotation as intrinsic z-y'-x'' (yaw, pitch, roll).
impl<T> From<Euler<T>> for mint::EulerAngles<T, mint::ExtraXYZ> {
    fn from(e: Euler<T>) -> Self {
        mint::EulerAngles::from([e.roll, e.pitch, e.yaw])
    }
}
