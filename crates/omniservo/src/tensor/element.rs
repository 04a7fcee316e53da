use super::TensorError;
use crate::bearing::BearingTriplet;
use crate::geometry::Pose2;

/// The eight elements of the 1D trifocal tensor in the order T111, T112, T121, T122, T211,
/// T212, T221, T222 — the order of kron(u, v, w) in eq. (2).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Tensor1D(pub [f64; 8]);

impl Tensor1D {
    /// Element names in storage order, for tables and CSV headers.
    pub const NAMES: [&'static str; 8] = [
        "T111", "T112", "T121", "T122", "T211", "T212", "T221", "T222",
    ];

    /// The metric tensor relating camera 1 (`initial`), camera 2 (`current`) and the target
    /// camera C3 at the origin: eq. (3).
    pub fn from_poses(initial: &Pose2, current: &Pose2) -> Self {
        let t1 = initial.target_in_frame();
        let t2 = current.target_in_frame();
        let (tx1, ty1, tx2, ty2) = (t1.x, t1.y, t2.x, t2.y);
        let (s1, c1) = initial.phi.sin_cos();
        let (s2, c2) = current.phi.sin_cos();
        Self([
            ty1 * s2 - ty2 * s1,
            -ty1 * c2 + ty2 * c1,
            ty1 * c2 + tx2 * s1,
            ty1 * s2 - tx2 * c1,
            -tx1 * s2 - ty2 * c1,
            tx1 * c2 - ty2 * s1,
            -tx1 * c2 + tx2 * c1,
            -tx1 * s2 + tx2 * s1,
        ])
    }

    /// Element T_ijk with the paper's 1-based indices.
    ///
    /// # Panics
    /// If an index is not 1 or 2.
    pub fn get(&self, i: usize, j: usize, k: usize) -> f64 {
        assert!((1..=2).contains(&i) && (1..=2).contains(&j) && (1..=2).contains(&k));
        self.0[(i - 1) * 4 + (j - 1) * 2 + (k - 1)]
    }

    pub fn t111(&self) -> f64 {
        self.0[0]
    }
    pub fn t112(&self) -> f64 {
        self.0[1]
    }
    pub fn t121(&self) -> f64 {
        self.0[2]
    }
    pub fn t122(&self) -> f64 {
        self.0[3]
    }
    pub fn t211(&self) -> f64 {
        self.0[4]
    }
    pub fn t212(&self) -> f64 {
        self.0[5]
    }
    pub fn t221(&self) -> f64 {
        self.0[6]
    }
    pub fn t222(&self) -> f64 {
        self.0[7]
    }

    /// The trifocal constraint (2) for one triplet: Σ T_ijk u_i v_j w_k.
    pub fn residual(&self, triplet: &BearingTriplet) -> f64 {
        triplet
            .kron_row()
            .iter()
            .zip(self.0.iter())
            .map(|(a, t)| a * t)
            .sum()
    }

    /// The two calibration constraints of §2.2, the second one corrected (docs/method.md):
    /// [−T111 + T122 + T212 + T221, T112 + T121 + T211 − T222], both zero for a true tensor.
    pub fn calibration_residuals(&self) -> [f64; 2] {
        let t = &self.0;
        [-t[0] + t[3] + t[5] + t[6], t[1] + t[2] + t[4] - t[7]]
    }

    /// The outputs (8): ξ1 = T112 + T121, ξ2 = T212 + T221.
    pub fn outputs(&self) -> [f64; 2] {
        [self.t112() + self.t121(), self.t212() + self.t221()]
    }

    pub fn scaled(&self, s: f64) -> Self {
        Self(self.0.map(|t| t * s))
    }

    pub fn norm(&self) -> f64 {
        self.0.iter().map(|t| t * t).sum::<f64>().sqrt()
    }

    pub fn is_finite(&self) -> bool {
        self.0.iter().all(|t| t.is_finite())
    }

    /// The tensor divided by its own T121, eq. (6) with T_N = T121: removes the unknown scale
    /// and sign of an estimate. Fails when T121 is too small to divide by (target abeam).
    pub fn normalized(&self) -> Result<Self, TensorError> {
        let n = self.norm();
        let t121 = self.t121();
        if !self.is_finite() || n <= 0.0 {
            return Err(TensorError::NonFiniteTensor);
        }
        if t121.abs() < NORMALIZER_TOLERANCE * n {
            return Err(TensorError::NearZeroNormalizer {
                element: "T121",
                relative: t121 / n,
            });
        }
        Ok(self.scaled(1.0 / t121))
    }

    /// Distance between two tensors as projective points: the smaller of ‖â − b̂‖ and
    /// ‖â + b̂‖ for the unit-norm versions â, b̂ (0 when equal up to scale and sign).
    pub fn projective_distance(&self, other: &Self) -> f64 {
        let (na, nb) = (self.norm(), other.norm());
        let (mut plus, mut minus) = (0.0, 0.0);
        for (a, b) in self.0.iter().zip(other.0.iter()) {
            let (a, b) = (a / na, b / nb);
            plus += (a + b) * (a + b);
            minus += (a - b) * (a - b);
        }
        plus.min(minus).sqrt()
    }
}

/// |T121| / ‖T‖ below which normalization is refused: the robot is near abeam of the target
/// (|φ2| → 90°) and every normalized element would blow up.
pub const NORMALIZER_TOLERANCE: f64 = 1e-6;
