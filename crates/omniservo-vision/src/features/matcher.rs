use super::describe::Descriptor;
use nalgebra::Point2;

/// The acceptance rules of a match.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct MatchParams {
    /// Largest ratio of the best to the second-best distance (Lowe's ratio test).
    pub ratio: f64,
    /// Largest distance of a kept match (distance² = 2 − 2·NCC of the patches).
    pub max_distance: f64,
}

impl Default for MatchParams {
    fn default() -> Self {
        Self {
            ratio: 0.8,
            max_distance: 0.9,
        }
    }
}

/// A correspondence: indices into the two descriptor lists, their pixels and distance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Match {
    pub a: usize,
    pub b: usize,
    pub pa: Point2<f64>,
    pub pb: Point2<f64>,
    pub distance: f64,
    /// How much larger the corner looks in `b` than in `a` (ratio of the best scales).
    pub scale: f64,
}

/// The smallest patch distance between two corners over all pairs of scales, so that a
/// corner seen from nearer in one image meets itself at another scale in the other.
/// Also returns the scale ratio (b over a) of the best pair.
fn distance(a: &Descriptor, b: &Descriptor) -> (f64, f64) {
    let (mut best, mut scale) = (f32::INFINITY, 1.0);
    for (pa, sa) in a.patches.iter().zip(&a.scales) {
        let Some(pa) = pa else { continue };
        for (pb, sb) in b.patches.iter().zip(&b.scales) {
            let Some(pb) = pb else { continue };
            let ncc: f32 = pa.iter().zip(pb).map(|(x, y)| x * y).sum();
            if 2.0 - 2.0 * ncc < best {
                (best, scale) = (2.0 - 2.0 * ncc, sb / sa);
            }
        }
    }
    (f64::from(best.max(0.0)).sqrt(), scale)
}

/// For every corner of `a`, its nearest corner in `b` when it passes the ratio test, stays
/// under the distance bound and is mutual (that corner's nearest in `a` is it).
pub fn match_features(a: &[Descriptor], b: &[Descriptor], p: &MatchParams) -> Vec<Match> {
    let ds: Vec<Vec<(f64, f64)>> = a
        .iter()
        .map(|x| b.iter().map(|y| distance(x, y)).collect())
        .collect();
    let d: Vec<Vec<f64>> = ds.iter().map(|r| r.iter().map(|x| x.0).collect()).collect();
    let nearest_in_a = |j: usize| (0..a.len()).min_by(|&i, &k| d[i][j].total_cmp(&d[k][j]));
    (0..a.len())
        .filter_map(|i| {
            let (mut best, mut second) = ((usize::MAX, f64::INFINITY), f64::INFINITY);
            for (j, &x) in d[i].iter().enumerate() {
                if x < best.1 {
                    second = best.1;
                    best = (j, x);
                } else if x < second {
                    second = x;
                }
            }
            let (j, x) = best;
            let ok = j != usize::MAX
                && x <= p.max_distance
                && x <= p.ratio * second
                && nearest_in_a(j) == Some(i);
            ok.then(|| Match {
                a: i,
                b: j,
                pa: a[i].position,
                pb: b[j].position,
                distance: x,
                scale: ds[i][j].1,
            })
        })
        .collect()
}
