use crate::bearing::BearingTriplet;
use crate::tensor::calibrated::reduce;
use crate::tensor::Tensor1D;

/// A triplet with everything scoring needs precomputed, so that a residual is four dot
/// products: the row kron(u, v, w) of (2) and its derivatives along θ1, θ2, θ3, as they are
/// and reduced to the calibrated subspace (where every model MSAC draws lies: six elements
/// instead of eight).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PreparedTriplet {
    rows: [[f64; 8]; 4],
    reduced_rows: [[f64; 6]; 4],
    pub(super) reduced: [f64; 6],
}

fn kron(u: [f64; 2], v: [f64; 2], w: [f64; 2]) -> [f64; 8] {
    let mut row = [0.0; 8];
    for (n, r) in row.iter_mut().enumerate() {
        *r = u[n >> 2] * v[(n >> 1) & 1] * w[n & 1];
    }
    row
}

fn dot8(a: &[f64; 8], b: &[f64; 8]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// A dot product of six, summed in two interleaved halves (no chain of six dependent adds).
fn dot6(a: &[f64; 6], b: &[f64; 6]) -> f64 {
    (a[0] * b[0] + a[2] * b[2] + a[4] * b[4]) + (a[1] * b[1] + a[3] * b[3] + a[5] * b[5])
}

impl PreparedTriplet {
    pub fn new(t: &BearingTriplet) -> Self {
        let m = [t.initial, t.current, t.target].map(|b| {
            let r = b.retina();
            [r.x, r.y]
        });
        let dm = m.map(|[s, c]| [c, -s]);
        let rows = [
            kron(m[0], m[1], m[2]),
            kron(dm[0], m[1], m[2]),
            kron(m[0], dm[1], m[2]),
            kron(m[0], m[1], dm[2]),
        ];
        let reduced_rows = rows.map(|r| reduce(&r));
        Self {
            rows,
            reduced_rows,
            reduced: reduced_rows[0],
        }
    }

    /// ‖∂f/∂(θ1, θ2, θ3)‖ under `t`: the Sampson weight of this triplet's row is its inverse.
    pub fn gradient_norm(&self, t: &Tensor1D) -> f64 {
        self.rows[1..]
            .iter()
            .map(|r| dot8(r, &t.0).powi(2))
            .sum::<f64>()
            .sqrt()
    }

    /// First-order (Sampson) angular distance to the constraint (2):
    /// |f| / ‖∂f/∂(θ1, θ2, θ3)‖, in radians, for f = Σ T_ijk u_i v_j w_k.
    pub fn residual(&self, t: &Tensor1D) -> f64 {
        self.residual2(t).sqrt()
    }

    /// The square of [`PreparedTriplet::residual`], without its square root.
    pub fn residual2(&self, t: &Tensor1D) -> f64 {
        let f = dot8(&self.rows[0], &t.0);
        let g2: f64 = self.rows[1..].iter().map(|r| dot8(r, &t.0).powi(2)).sum();
        if g2 > 0.0 {
            f * f / g2
        } else if f == 0.0 {
            0.0
        } else {
            f64::INFINITY
        }
    }
}

impl PreparedTriplet {
    /// [`PreparedTriplet::residual2`] for the tensor of coordinates `s` in the calibrated
    /// subspace (`calibrated::reduce` of a calibrated tensor): the same value from six
    /// elements.
    pub(super) fn residual2_calibrated(&self, s: &[f64; 6]) -> f64 {
        let (f2, g2) = self.sampson_terms(s);
        if g2 > 0.0 {
            f2 / g2
        } else if f2 == 0.0 {
            0.0
        } else {
            f64::INFINITY
        }
    }

    /// The rows of (2) and of its derivatives along θ1, θ2, θ3 in calibrated coordinates.
    pub(super) fn reduced_rows(&self) -> &[[f64; 6]; 4] {
        &self.reduced_rows
    }

    /// f² and ‖∂f/∂θ‖² of (2) at `s`.
    fn sampson_terms(&self, s: &[f64; 6]) -> (f64, f64) {
        let [r0, r1, r2, r3] = &self.reduced_rows;
        let f = dot6(r0, s);
        let (g1, g2, g3) = (dot6(r1, s), dot6(r2, s), dot6(r3, s));
        (f * f, g1 * g1 + g2 * g2 + g3 * g3)
    }
}

/// The angular residual of one triplet under a tensor: how far, to first order in radians,
/// its bearings are from satisfying (2). A geometric error, unlike the raw algebraic residual.
pub fn angular_residual(t: &Tensor1D, triplet: &BearingTriplet) -> f64 {
    PreparedTriplet::new(triplet).residual(t)
}
