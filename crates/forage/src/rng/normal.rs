//! Normal draws by Marsaglia and Tsang's ziggurat (J. Stat. Softw. 5(8), 2000), in the
//! floating-point form of Doornik (2005): 128 layers of equal area under the density, a draw
//! that lands inside its layer's rectangle (about 99 % of them) costing one 64-bit draw, a
//! table look-up and a comparison. The tables are those `Ziggurat::computed` gives with the
//! library's portable `exp` and `ln` (`crate::math`), written out in `normal_tables`; the wedge
//! and tail tests use the same functions, so every draw is the same on every platform.

use super::Rng;
use super::normal_tables::{DENSITY, EDGE, INSIDE};
use crate::math;
use rand::Rng as _;

/// Layers of the ziggurat.
const LAYERS: usize = 128;
/// Where the tail begins: the x of the base layer's right edge.
const TAIL_START: f64 = 3.442_619_855_899;
/// The area of each layer (the base layer's includes the tail).
#[cfg(test)]
const LAYER_AREA: f64 = 9.912_563_035_262_17e-3;

/// The layers' right edges and the density there.
struct Ziggurat {
    /// `edge[0]` is the base layer's width (its area ÷ the density at the tail), `edge[1]` the
    /// tail's start, falling to `edge[LAYERS] = 0` at the top.
    edge: [f64; LAYERS + 1],
    /// `edge[i + 1] / edge[i]`: a draw with |u| below it lies inside layer i's rectangle.
    inside: [f64; LAYERS],
    /// The density exp(−x²/2) at each edge.
    density: [f64; LAYERS + 1],
}

fn density(x: f64) -> f64 {
    math::exp(-0.5 * x * x)
}

impl Ziggurat {
    /// The tables from the constants above.
    #[cfg(test)]
    fn computed() -> Ziggurat {
        let mut edge = [0.0; LAYERS + 1];
        edge[0] = LAYER_AREA / density(TAIL_START);
        edge[1] = TAIL_START;
        for i in 2..LAYERS {
            // Each layer has the same area: its height times the wider edge below it.
            edge[i] = (-2.0 * math::ln(LAYER_AREA / edge[i - 1] + density(edge[i - 1]))).sqrt();
        }
        edge[LAYERS] = 0.0;
        let inside = std::array::from_fn(|i| edge[i + 1] / edge[i]);
        let density = edge.map(density);
        Ziggurat { edge, inside, density }
    }
}

/// The tables every draw reads.
static ZIGGURAT: Ziggurat = Ziggurat { edge: EDGE, inside: INSIDE, density: DENSITY };

/// A uniform draw in [0, 1) from the top 53 bits of `bits`.
fn unit(bits: u64) -> f64 {
    (bits >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// A standard normal draw.
pub fn standard_normal(rng: &mut Rng) -> f64 {
    let z = &ZIGGURAT;
    loop {
        let bits = rng.next_u64();
        // The low 7 bits pick the layer; the top 53 give u in [−1, 1), apart from them.
        let layer = (bits & (LAYERS as u64 - 1)) as usize;
        let u = 2.0 * unit(bits) - 1.0;
        if u.abs() < z.inside[layer] {
            return u * z.edge[layer];
        }
        if layer == 0 {
            return tail(rng, u < 0.0);
        }
        // In the wedge between the rectangle and the curve: accept by the density itself.
        let x = u * z.edge[layer];
        let height = z.density[layer + 1] + unit(rng.next_u64()) * (z.density[layer] - z.density[layer + 1]);
        if height < density(x) {
            return x;
        }
    }
}

/// A draw from the normal's tail beyond `TAIL_START` (Marsaglia's method), on the given side.
fn tail(rng: &mut Rng, negative: bool) -> f64 {
    loop {
        // 1 − unit is in (0, 1], so the logarithms are finite.
        let x = -math::ln(1.0 - unit(rng.next_u64())) / TAIL_START;
        let y = -math::ln(1.0 - unit(rng.next_u64()));
        if y + y >= x * x {
            let value = TAIL_START + x;
            return if negative { -value } else { value };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The layers tile the area under the density: each has the stated area, and the top one
    /// ends at the curve's peak.
    #[test]
    fn the_layers_have_equal_areas() {
        let z = &ZIGGURAT;
        for i in 1..LAYERS - 1 {
            let area = z.edge[i] * (z.density[i + 1] - z.density[i]);
            // Each edge comes from the one below, so rounding accumulates up the layers.
            assert!((area - LAYER_AREA).abs() < 1e-9 * LAYER_AREA, "layer {i}: {area}");
        }
        // The top layer reaches the peak (density 1 at 0) to within the constants' precision.
        let top = z.edge[LAYERS - 1] * (1.0 - z.density[LAYERS - 1]);
        assert!((top - LAYER_AREA).abs() < 1e-9, "top layer {top}");
    }

    /// The tables written out are, bit for bit, the ones the constants and `math` give.
    #[test]
    fn the_tables_are_the_ones_computed() {
        let computed = Ziggurat::computed();
        let bits = |xs: &[f64]| xs.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&computed.edge), bits(&ZIGGURAT.edge));
        assert_eq!(bits(&computed.inside), bits(&ZIGGURAT.inside));
        assert_eq!(bits(&computed.density), bits(&ZIGGURAT.density));
    }

    /// A million draws follow the standard normal: mean, variance, the share beyond 3, and the
    /// counts in bins of the normal's deciles (a χ² test; the 0.1 % point of χ² with 9 degrees
    /// of freedom is 27.9).
    #[test]
    fn draws_are_standard_normal() {
        let mut rng = Rng::new(7);
        let n = 1_000_000;
        let draws: Vec<f64> = (0..n).map(|_| standard_normal(&mut rng)).collect();
        let mean = draws.iter().sum::<f64>() / n as f64;
        let var = draws.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1) as f64;
        assert!(mean.abs() < 5.0 / (n as f64).sqrt(), "mean {mean}");
        assert!((var - 1.0).abs() < 5.0 * (2.0 / n as f64).sqrt(), "variance {var}");
        let beyond_3 = draws.iter().filter(|x| x.abs() > 3.0).count() as f64 / n as f64;
        // P(|Z| > 3) = 0.0026998; its binomial sd at a million draws is 5.2·10⁻⁵.
        assert!((beyond_3 - 0.002_699_8).abs() < 5.0 * 5.2e-5, "beyond 3: {beyond_3}");
        let beyond_tail = draws.iter().filter(|x| x.abs() > TAIL_START).count() as f64 / n as f64;
        // P(|Z| > 3.4426) = 5.761·10⁻⁴: the tail's share, drawn by its own method.
        assert!((beyond_tail - 5.761e-4).abs() < 5.0 * 2.4e-5, "beyond the tail's start: {beyond_tail}");
        let deciles = [
            -1.281_551_6,
            -0.841_621_2,
            -0.524_400_5,
            -0.253_347_1,
            0.0,
            0.253_347_1,
            0.524_400_5,
            0.841_621_2,
            1.281_551_6,
        ];
        let mut bins = [0usize; 10];
        for &x in &draws {
            bins[deciles.iter().filter(|&&d| x > d).count()] += 1;
        }
        let expected = n as f64 / 10.0;
        let chi2: f64 = bins.iter().map(|&b| (b as f64 - expected) * (b as f64 - expected) / expected).sum();
        assert!(chi2 < 27.9, "χ² {chi2} over the deciles: {bins:?}");
    }
}
