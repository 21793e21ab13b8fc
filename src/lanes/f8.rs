//! Eight f32 lanes as plain arrays: every operation is a fixed loop of eight, inlined always,
//! which LLVM's SLP vectoriser turns into one 256-bit instruction inside a function compiled
//! for AVX2 (`super::kernel`), and into two 128-bit ones elsewhere. No intrinsics, no unsafe.

use std::ops::{Add, BitAnd, BitOr, BitXor, Div, Mul, Neg, Not, Sub};

/// Eight f32 lanes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C, align(32))]
pub struct F8(pub [f32; 8]);

/// Eight lane masks: all ones (-1) for true, 0 for false.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[repr(C, align(32))]
pub struct M8(pub [i32; 8]);

macro_rules! lanes {
    (|$i:ident| $e:expr) => {{
        let mut o = [Default::default(); 8];
        let mut $i = 0;
        while $i < 8 {
            o[$i] = $e;
            $i += 1;
        }
        o
    }};
}

impl F8 {
    pub const ZERO: F8 = F8([0.0; 8]);
    pub const ONE: F8 = F8([1.0; 8]);

    #[inline(always)]
    pub fn splat(v: f32) -> F8 {
        F8([v; 8])
    }
    #[inline(always)]
    pub fn sqrt(self) -> F8 {
        F8(lanes!(|i| self.0[i].sqrt()))
    }
    #[inline(always)]
    pub fn floor(self) -> F8 {
        F8(lanes!(|i| self.0[i].floor()))
    }
    #[inline(always)]
    pub fn abs(self) -> F8 {
        F8(lanes!(|i| f32::from_bits(
            self.0[i].to_bits() & 0x7fff_ffff
        )))
    }
    /// The smaller, as `minps` takes it (the second if either is NaN).
    #[inline(always)]
    pub fn min(self, o: F8) -> F8 {
        F8(lanes!(|i| if self.0[i] < o.0[i] {
            self.0[i]
        } else {
            o.0[i]
        }))
    }
    #[inline(always)]
    pub fn max(self, o: F8) -> F8 {
        F8(lanes!(|i| if self.0[i] > o.0[i] {
            self.0[i]
        } else {
            o.0[i]
        }))
    }
    #[inline(always)]
    pub fn lt(self, o: F8) -> M8 {
        M8(lanes!(|i| -((self.0[i] < o.0[i]) as i32)))
    }
    #[inline(always)]
    pub fn le(self, o: F8) -> M8 {
        M8(lanes!(|i| -((self.0[i] <= o.0[i]) as i32)))
    }
    #[inline(always)]
    pub fn gt(self, o: F8) -> M8 {
        M8(lanes!(|i| -((self.0[i] > o.0[i]) as i32)))
    }
    #[inline(always)]
    pub fn ge(self, o: F8) -> M8 {
        M8(lanes!(|i| -((self.0[i] >= o.0[i]) as i32)))
    }
    #[inline(always)]
    pub fn eq(self, o: F8) -> M8 {
        M8(lanes!(|i| -((self.0[i] == o.0[i]) as i32)))
    }
    /// `self` where `m`, else `other`.
    #[inline(always)]
    pub fn or_else(self, m: M8, other: F8) -> F8 {
        F8(lanes!(|i| f32::from_bits(
            (self.0[i].to_bits() & m.0[i] as u32) | (other.0[i].to_bits() & !m.0[i] as u32)
        )))
    }
    /// `self` where `m`, else 0.
    #[inline(always)]
    pub fn and(self, m: M8) -> F8 {
        F8(lanes!(|i| f32::from_bits(
            self.0[i].to_bits() & m.0[i] as u32
        )))
    }
    /// `self` with the sign of `s`.
    #[inline(always)]
    pub fn copysign(self, s: F8) -> F8 {
        F8(lanes!(|i| f32::from_bits(
            (self.0[i].to_bits() & 0x7fff_ffff) | (s.0[i].to_bits() & 0x8000_0000)
        )))
    }
    #[inline(always)]
    pub fn to_i32(self) -> [i32; 8] {
        lanes!(|i| self.0[i] as i32)
    }
}

impl M8 {
    pub const NONE: M8 = M8([0; 8]);
    pub const ALL: M8 = M8([-1; 8]);
    #[inline(always)]
    pub fn any(self) -> bool {
        (self.0[0]
            | self.0[1]
            | self.0[2]
            | self.0[3]
            | self.0[4]
            | self.0[5]
            | self.0[6]
            | self.0[7])
            != 0
    }
    #[inline(always)]
    pub fn and_not(self, o: M8) -> M8 {
        M8(lanes!(|i| self.0[i] & !o.0[i]))
    }
    /// Lanes whose value equals `v`.
    #[inline(always)]
    pub fn of_i32(a: [i32; 8], v: i32) -> M8 {
        M8(lanes!(|i| -((a[i] == v) as i32)))
    }
}

macro_rules! binop {
    ($t:ident, $f:ident, $op:tt) => {
        impl $t for F8 {
            type Output = F8;
            #[inline(always)]
            fn $f(self, o: F8) -> F8 {
                F8(lanes!(|i| self.0[i] $op o.0[i]))
            }
        }
        impl $t<f32> for F8 {
            type Output = F8;
            #[inline(always)]
            fn $f(self, o: f32) -> F8 {
                F8(lanes!(|i| self.0[i] $op o))
            }
        }
    };
}
binop!(Add, add, +);
binop!(Sub, sub, -);
binop!(Mul, mul, *);
binop!(Div, div, /);

impl Neg for F8 {
    type Output = F8;
    #[inline(always)]
    fn neg(self) -> F8 {
        F8(lanes!(|i| -self.0[i]))
    }
}

impl BitAnd for M8 {
    type Output = M8;
    #[inline(always)]
    fn bitand(self, o: M8) -> M8 {
        M8(lanes!(|i| self.0[i] & o.0[i]))
    }
}
impl BitOr for M8 {
    type Output = M8;
    #[inline(always)]
    fn bitor(self, o: M8) -> M8 {
        M8(lanes!(|i| self.0[i] | o.0[i]))
    }
}
impl BitXor for M8 {
    type Output = M8;
    #[inline(always)]
    fn bitxor(self, o: M8) -> M8 {
        M8(lanes!(|i| self.0[i] ^ o.0[i]))
    }
}
impl Not for M8 {
    type Output = M8;
    #[inline(always)]
    fn not(self) -> M8 {
        M8(lanes!(|i| !self.0[i]))
    }
}

/// Three lanes of vectors.
#[derive(Clone, Copy, Debug, Default)]
pub struct V8 {
    pub x: F8,
    pub y: F8,
    pub z: F8,
}

impl V8 {
    #[inline(always)]
    pub fn splat(v: [f32; 3]) -> V8 {
        V8 {
            x: F8::splat(v[0]),
            y: F8::splat(v[1]),
            z: F8::splat(v[2]),
        }
    }
    #[inline(always)]
    pub fn dot(self, o: V8) -> F8 {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    #[inline(always)]
    pub fn dot3(self, o: [f32; 3]) -> F8 {
        self.x * o[0] + self.y * o[1] + self.z * o[2]
    }
    /// `o` − self, for a point `o` the same in every lane.
    #[inline(always)]
    pub fn from_to(self, o: [f32; 3]) -> V8 {
        V8 {
            x: F8::splat(o[0]) - self.x,
            y: F8::splat(o[1]) - self.y,
            z: F8::splat(o[2]) - self.z,
        }
    }
    #[inline(always)]
    pub fn minus(self, o: [f32; 3]) -> V8 {
        V8 {
            x: self.x - o[0],
            y: self.y - o[1],
            z: self.z - o[2],
        }
    }
    /// `e` added to every component.
    #[inline(always)]
    pub fn plus(self, e: F8) -> V8 {
        V8 {
            x: self.x + e,
            y: self.y + e,
            z: self.z + e,
        }
    }
    #[inline(always)]
    pub fn scale(self, s: F8) -> V8 {
        V8 {
            x: self.x * s,
            y: self.y * s,
            z: self.z * s,
        }
    }
    #[inline(always)]
    pub fn or_else(self, m: M8, o: V8) -> V8 {
        V8 {
            x: self.x.or_else(m, o.x),
            y: self.y.or_else(m, o.y),
            z: self.z.or_else(m, o.z),
        }
    }
    #[inline(always)]
    pub fn and(self, m: M8) -> V8 {
        V8 {
            x: self.x.and(m),
            y: self.y.and(m),
            z: self.z.and(m),
        }
    }
    /// `self + s·d`.
    #[inline(always)]
    pub fn along(self, s: F8, d: V8) -> V8 {
        V8 {
            x: self.x + s * d.x,
            y: self.y + s * d.y,
            z: self.z + s * d.z,
        }
    }
}

impl Neg for V8 {
    type Output = V8;
    #[inline(always)]
    fn neg(self) -> V8 {
        V8 {
            x: -self.x,
            y: -self.y,
            z: -self.z,
        }
    }
}

impl Add for V8 {
    type Output = V8;
    #[inline(always)]
    fn add(self, o: V8) -> V8 {
        V8 {
            x: self.x + o.x,
            y: self.y + o.y,
            z: self.z + o.z,
        }
    }
}

impl Sub for V8 {
    type Output = V8;
    #[inline(always)]
    fn sub(self, o: V8) -> V8 {
        V8 {
            x: self.x - o.x,
            y: self.y - o.y,
            z: self.z - o.z,
        }
    }
}

impl Mul for V8 {
    type Output = V8;
    #[inline(always)]
    fn mul(self, o: V8) -> V8 {
        V8 {
            x: self.x * o.x,
            y: self.y * o.y,
            z: self.z * o.z,
        }
    }
}
