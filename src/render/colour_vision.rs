//! Colour-vision deficiency, simulated, and colour difference: whether the kinds' colours
//! stay apart for viewers with protanopia, deuteranopia or tritanopia (issue 16).
//!
//! Simulation: Machado, Oliveira & Fernandes (2009), severity 1.0, applied to linear RGB.
//! Difference: CIEDE2000 between CIELAB colours (D65 white). About 2.3 is just noticeable;
//! colours meant to be told apart at a glance should differ by well over 10.

/// A kind of dichromacy.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Deficiency {
    Protanopia,
    Deuteranopia,
    Tritanopia,
}

impl Deficiency {
    pub const ALL: [Deficiency; 3] = [
        Deficiency::Protanopia,
        Deficiency::Deuteranopia,
        Deficiency::Tritanopia,
    ];

    fn matrix(self) -> [[f64; 3]; 3] {
        match self {
            Deficiency::Protanopia => [
                [0.152286, 1.052583, -0.204868],
                [0.114503, 0.786281, 0.099216],
                [-0.003882, -0.048116, 1.051998],
            ],
            Deficiency::Deuteranopia => [
                [0.367322, 0.860646, -0.227968],
                [0.280085, 0.672501, 0.047413],
                [-0.011820, 0.042940, 0.968881],
            ],
            Deficiency::Tritanopia => [
                [1.255528, -0.076749, -0.178779],
                [-0.078411, 0.930809, 0.147602],
                [0.004733, 0.691367, 0.303900],
            ],
        }
    }
}

/// A linear RGB colour as a viewer with `deficiency` sees it (linear RGB, clamped to 0..1).
pub fn simulate(linear: [f64; 3], deficiency: Deficiency) -> [f64; 3] {
    let m = deficiency.matrix();
    std::array::from_fn(|i| {
        (m[i][0] * linear[0] + m[i][1] * linear[1] + m[i][2] * linear[2]).clamp(0.0, 1.0)
    })
}

/// CIELAB (D65) of a linear RGB colour (sRGB primaries).
pub fn lab(linear: [f64; 3]) -> [f64; 3] {
    let [r, g, b] = linear;
    let x = (0.4124 * r + 0.3576 * g + 0.1805 * b) / 0.95047;
    let y = 0.2126 * r + 0.7152 * g + 0.0722 * b;
    let z = (0.0193 * r + 0.1192 * g + 0.9505 * b) / 1.08883;
    let f = |t: f64| {
        if t > 216.0 / 24389.0 {
            t.cbrt()
        } else {
            (24389.0 / 27.0 * t + 16.0) / 116.0
        }
    };
    let (fx, fy, fz) = (f(x), f(y), f(z));
    [116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)]
}

/// CIEDE2000 colour difference of two CIELAB colours (Sharma, Wu & Dalal 2005).
pub fn ciede2000(a: [f64; 3], b: [f64; 3]) -> f64 {
    let [l1, a1, b1] = a;
    let [l2, a2, b2] = b;
    let c_mean = (a1.hypot(b1) + a2.hypot(b2)) * 0.5;
    let c7 = c_mean.powi(7);
    let g = 0.5 * (1.0 - (c7 / (c7 + 25f64.powi(7))).sqrt());
    let (a1p, a2p) = ((1.0 + g) * a1, (1.0 + g) * a2);
    let (c1p, c2p) = (a1p.hypot(b1), a2p.hypot(b2));
    let hue = |b: f64, a: f64| {
        if b == 0.0 && a == 0.0 {
            0.0
        } else {
            b.atan2(a).to_degrees().rem_euclid(360.0)
        }
    };
    let (h1p, h2p) = (hue(b1, a1p), hue(b2, a2p));
    let dl = l2 - l1;
    let dc = c2p - c1p;
    let mut dh = h2p - h1p;
    if c1p * c2p == 0.0 {
        dh = 0.0;
    } else if dh > 180.0 {
        dh -= 360.0;
    } else if dh < -180.0 {
        dh += 360.0;
    }
    let d_big_h = 2.0 * (c1p * c2p).sqrt() * (dh.to_radians() * 0.5).sin();
    let l_mean = (l1 + l2) * 0.5;
    let cp_mean = (c1p + c2p) * 0.5;
    let h_mean = if c1p * c2p == 0.0 {
        h1p + h2p
    } else if (h1p - h2p).abs() <= 180.0 {
        (h1p + h2p) * 0.5
    } else if h1p + h2p < 360.0 {
        (h1p + h2p + 360.0) * 0.5
    } else {
        (h1p + h2p - 360.0) * 0.5
    };
    let cos = |deg: f64| deg.to_radians().cos();
    let t =
        1.0 - 0.17 * cos(h_mean - 30.0) + 0.24 * cos(2.0 * h_mean) + 0.32 * cos(3.0 * h_mean + 6.0)
            - 0.20 * cos(4.0 * h_mean - 63.0);
    let d_theta = 30.0 * (-((h_mean - 275.0) / 25.0).powi(2)).exp();
    let cp7 = cp_mean.powi(7);
    let r_c = 2.0 * (cp7 / (cp7 + 25f64.powi(7))).sqrt();
    let s_l = 1.0 + 0.015 * (l_mean - 50.0).powi(2) / (20.0 + (l_mean - 50.0).powi(2)).sqrt();
    let s_c = 1.0 + 0.045 * cp_mean;
    let s_h = 1.0 + 0.015 * cp_mean * t;
    let r_t = -(2.0 * d_theta).to_radians().sin() * r_c;
    ((dl / s_l).powi(2)
        + (dc / s_c).powi(2)
        + (d_big_h / s_h).powi(2)
        + r_t * (dc / s_c) * (d_big_h / s_h))
        .sqrt()
}

/// The smallest CIEDE2000 difference between any two of `colours` (linear RGB) as seen by a
/// viewer with `deficiency` (`None`: typical colour vision), and which pair.
pub fn closest_pair(
    colours: &[[f64; 3]],
    deficiency: Option<Deficiency>,
) -> Option<(f64, usize, usize)> {
    let seen: Vec<[f64; 3]> = colours
        .iter()
        .map(|&c| lab(deficiency.map_or(c, |d| simulate(c, d))))
        .collect();
    let mut best: Option<(f64, usize, usize)> = None;
    for i in 0..seen.len() {
        for j in i + 1..seen.len() {
            let d = ciede2000(seen[i], seen[j]);
            if best.is_none_or(|(b, _, _)| d < b) {
                best = Some((d, i, j));
            }
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Pairs from Sharma, Wu & Dalal's CIEDE2000 test data (their table 1, pairs 1, 7, 13
    /// and 25).
    #[test]
    fn ciede2000_matches_the_published_test_data() {
        let cases = [
            ([50.0, 2.6772, -79.7751], [50.0, 0.0, -82.7485], 2.0425),
            ([50.0, 0.0, 0.0], [50.0, -1.0, 2.0], 2.3669),
            ([50.0, 2.49, -0.001], [50.0, -2.49, 0.0011], 7.2195),
            (
                [60.2574, -34.0099, 36.2677],
                [60.4626, -34.1751, 39.4387],
                1.2644,
            ),
        ];
        for (a, b, want) in cases {
            let got = ciede2000(a, b);
            assert!((got - want).abs() < 1e-4, "{a:?} {b:?}: {got} != {want}");
        }
    }

    #[test]
    fn red_and_green_collapse_under_deuteranopia_but_not_for_typical_vision() {
        let lin = |c: (f32, f32, f32)| {
            let [r, g, b, _] = crate::scene::geometry::linear_rgba(c);
            [r, g, b].map(f64::from)
        };
        let red = lin((0.80, 0.16, 0.14));
        let green = lin((0.15, 0.62, 0.30));
        let typical = closest_pair(&[red, green], None).unwrap().0;
        let deutan = closest_pair(&[red, green], Some(Deficiency::Deuteranopia))
            .unwrap()
            .0;
        assert!(typical > 50.0 && deutan < 10.0, "{typical} {deutan}");
    }
}
