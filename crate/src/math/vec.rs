//! The 2D vector type of the physics maths (f64).

/// A 2D vector of f64, the working type of the friction maths.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct V2 {
    /// x component.
    pub x: f64,
    /// y component.
    pub y: f64,
}

impl V2 {
    /// Builds a vector.
    pub const fn new(x: f64, y: f64) -> Self {
        Self { x, y }
    }
    /// Dot product.
    pub fn dot(self, o: V2) -> f64 {
        self.x * o.x + self.y * o.y
    }
    /// The z component of the 3D cross product.
    pub fn cross(self, o: V2) -> f64 {
        self.x * o.y - self.y * o.x
    }
    /// Euclidean length.
    pub fn len(self) -> f64 {
        libm::sqrt(self.dot(self))
    }
    /// The vector turned by +90 degrees (z x self).
    pub fn perp(self) -> V2 {
        V2::new(-self.y, self.x)
    }
    /// The vector turned by `angle` radians, given its cosine and sine.
    pub fn rotated(self, c: f64, s: f64) -> V2 {
        V2::new(c * self.x - s * self.y, s * self.x + c * self.y)
    }
}

impl core::ops::Add for V2 {
    type Output = V2;
    fn add(self, o: V2) -> V2 {
        V2::new(self.x + o.x, self.y + o.y)
    }
}
impl core::ops::Sub for V2 {
    type Output = V2;
    fn sub(self, o: V2) -> V2 {
        V2::new(self.x - o.x, self.y - o.y)
    }
}
impl core::ops::Mul<f64> for V2 {
    type Output = V2;
    fn mul(self, k: f64) -> V2 {
        V2::new(self.x * k, self.y * k)
    }
}
impl core::ops::Neg for V2 {
    type Output = V2;
    fn neg(self) -> V2 {
        V2::new(-self.x, -self.y)
    }
}
