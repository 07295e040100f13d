use super::*;
use crate::UniformBSpline;
use glam::DVec3;

fn quartics() -> Vec<SpeedQuartic> {
    let d: Vec<DVec3> = (0..12)
        .map(|i| {
            let x = i as f64;
            DVec3::new((x * 0.9).sin() * 4.0, (x * 0.4).cos() * 3.0, x * x * 0.05)
        })
        .collect();
    UniformBSpline::fit(&d).unwrap().segments().iter().map(SpeedQuartic::new).collect()
}

fn cutter(quartics: &[SpeedQuartic]) -> Cutter {
    let mut c = Cutter::new(quartics.len(), 4e-7);
    c.tolerance.quadrature = 1e-9;
    c
}

#[test]
fn the_midpoint_quartic_is_the_squared_speed() {
    for q in quartics() {
        for (ta, tb) in [(0.0, 1.0), (0.25, 0.5), (0.75, 0.875)] {
            let p = midpoint_quartic(&q.0, ta, tb - ta);
            for k in 0..=10 {
                let y = k as f64 / 10.0 - 0.5;
                let shifted = p.iter().rev().fold(0.0, |acc, c| acc * y + c);
                let t = ta + (tb - ta) * (0.5 + y);
                let direct = q.speed(t).powi(2);
                assert!((shifted - direct).abs() <= 1e-12 * direct.max(1.0), "{shifted} vs {direct}");
            }
        }
    }
}

#[test]
fn the_inverse_reproduces_a_monotone_sextic() {
    // τ(σ) = σ + σ²(1 - σ)²(0.3 - 0.4σ + 0.2σ²): its slopes at the ends and three interior
    // points determine it, so the interpolant is exact (and monotone: τ' > 0 on [0, 1]).
    let tau = |x: f64| x + x * x * (1.0 - x) * (1.0 - x) * (0.3 - 0.4 * x + 0.2 * x * x);
    let slope = |x: f64| (tau(x + 1e-7) - tau(x - 1e-7)) / 2e-7;
    let xs = [0.15, 0.5, 0.85];
    let (h, monotone) = inverse_sextic(1.0, [1.0 / slope(0.0), 1.0 / slope(1.0)], xs.map(|x| (x, tau(x))));
    assert_eq!(monotone.bits(), 1);
    for k in 0..=20 {
        let x = k as f64 / 20.0;
        assert!((sextic(&h, x) - tau(x)).abs() < 1e-8, "σ = {x}");
    }
    // A sextic that doubles back is refused.
    let (_, monotone) = inverse_sextic(1.0, [1.0, 1.0], [(0.2, 0.3), (0.5, 0.7), (0.8, 0.4)]);
    assert_eq!(monotone.bits(), 0);
}

#[test]
fn every_lane_width_decides_the_same_bits() {
    let quartics = quartics();
    let cutter = cutter(&quartics);
    let bits = |o: &Outcome| {
        let mut v = vec![o.len.to_bits(), o.err.to_bits()];
        v.extend(o.h.map(f64::to_bits));
        v.extend([u64::from(o.length_ok), u64::from(o.inverse_ok), u64::from(o.scaled_ok)]);
        v
    };
    for block in quartics.chunks_exact(4) {
        let four = Candidates::<f64x4> {
            q: std::array::from_fn(|k| f64x4::from_fn(|l| block[l].0[k])),
            ta: f64x4::splat(0.0),
            tb: f64x4::splat(1.0),
            inv_dt: f64x4::splat(1.0),
        };
        let wide = cutter.evaluate(&four, true).outcomes();
        for (l, q) in block.iter().enumerate() {
            let [one, ..] = cutter
                .evaluate(&Candidates::<f64> { q: q.0, ta: 0.0, tb: 1.0, inv_dt: 1.0 }, true)
                .outcomes();
            assert_eq!(bits(&wide[l]), bits(&one), "lane {l}");
            // And as either half of a pair of lanes, on a piece of the segment.
            let two = Candidates::<f64x2> {
                q: q.0.map(f64x2::splat),
                ta: f64x2::from_array([0.25, 0.5]),
                tb: f64x2::from_array([0.5, 0.75]),
                inv_dt: f64x2::splat(4.0),
            };
            let pair = cutter.evaluate(&two, false).outcomes();
            for (i, (ta, tb)) in [(0.25, 0.5), (0.5, 0.75)].into_iter().enumerate() {
                let [one, ..] =
                    cutter.evaluate(&Candidates::<f64> { q: q.0, ta, tb, inv_dt: 4.0 }, false).outcomes();
                assert_eq!(bits(&pair[i]), bits(&one), "half {i}");
            }
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[test]
fn the_avx_pass_gives_the_bits_of_the_sse2_pass() {
    // 4k + 3 segments: whole blocks and a remainder; some cut.
    let quartics: Vec<SpeedQuartic> = quartics().into_iter().cycle().take(4 * 37 + 3).collect();
    let bits = |c: &Cutter| {
        let mut v: Vec<u64> = c.seg_first.iter().map(|&i| u64::from(i)).collect();
        for p in &c.pieces {
            v.extend([p.s0.to_bits(), p.u0.to_bits()]);
            v.extend(p.h.map(f64::to_bits));
        }
        v.extend([c.s.to_bits(), c.budget.spent.to_bits()]);
        v
    };
    let n = quartics.len();
    let (mut sse, mut avx) = (Cutter::new(n, 1e-9), Cutter::new(n, 1e-9));
    assert!(sse.whole_segments::<f64x4>(n, |i| quartics[i], &(0.0..=f64::INFINITY)));
    let ran = crate::avx::dispatch(
        &mut avx,
        |c| c.whole_segments::<crate::avx::F64x4>(n, |i| quartics[i], &(0.0..=f64::INFINITY)),
        |_| false,
    );
    if !ran {
        eprintln!("no AVX on this processor: the SSE2 pass alone runs");
        return;
    }
    assert!(sse.pieces.len() > quartics.len(), "{} pieces: none cut", sse.pieces.len());
    assert_eq!(bits(&sse), bits(&avx));
}

/// Cuts `quartics` to `accuracy` as [`cut`] does, on the SSE2 pass.
fn settled(quartics: &[SpeedQuartic], accuracy: f64) -> Cutter {
    let mut c = Cutter::new(quartics.len(), accuracy);
    assert!(c.whole_segments::<f64x4>(quartics.len(), |i| quartics[i], &(0.0..=f64::INFINITY)));
    assert_eq!(c.quartics, quartics);
    c
}

#[test]
fn a_segment_spends_what_the_segments_before_it_left() {
    // Ten segments of constant speed, each settled with its real outcome (no error) except
    // one, settled as if its estimate were `e`: a budget (half the accuracy) of 2e gives
    // each segment a share of e / 5.
    let flat = [SpeedQuartic([1.0, 0.0, 0.0, 0.0, 0.0]); 10];
    let e = 1e-6;
    let settle = |at: usize| {
        let mut c = Cutter::new(flat.len(), 4.0 * e);
        c.quartics = flat.to_vec();
        let whole = Candidates::<f64> { q: flat[0].0, ta: 0.0, tb: 1.0, inv_dt: 1.0 };
        let [exact, ..] = c.evaluate(&whole, true).outcomes();
        assert_eq!((exact.err, exact.inverse_ok), (0.0, true));
        for seg in 0..flat.len() {
            c.settle_whole(seg, &Outcome { err: if seg == at { e } else { 0.0 }, ..exact });
        }
        c
    };
    let c = settle(9);
    assert_eq!(c.pieces.len(), 10, "after nine segments that spent nothing, e fits");
    assert_eq!(c.budget.spent, e);
    let c = settle(0);
    assert_eq!(c.pieces.len(), 11, "first, e is more than its share: it is cut in two");
    assert_eq!(c.budget.spent, 0.0);
    // With four shares unspent before it, its allowance is exactly 5 shares = e.
    let c = settle(4);
    assert_eq!((c.pieces.len(), c.budget.spent), (10, e));
}

#[test]
fn a_curve_far_from_unit_size_is_given_up_at_its_first_segments() {
    let range = 2f64.powi(-80)..=2f64.powi(80);
    // `scale` times a unit segment's squared speed, on 100 segments; how many were asked for.
    let run = |scale: f64, stationary_start: usize| {
        let asked = std::cell::Cell::new(0);
        let quartic = |i: usize| {
            asked.set(asked.get() + 1);
            let q = if i < stationary_start { [0.0; 5] } else { [1.0, 0.5, 0.2, 0.1, 0.3] };
            SpeedQuartic(q.map(|c| c * scale))
        };
        let cut = cut(100, quartic, 1e-6 * scale.sqrt(), range.clone()).unwrap();
        (cut.map(|c| (c.pieces.len(), c.quartics.len())), asked.get())
    };
    let (unit, asked) = run(1.0, 0);
    assert_eq!((unit.map(|u| u.1), asked), (Some(100), 100));
    // Beyond 2^80 (and squares that overflowed to ∞ or NaN): given up in the first block.
    for scale in [1e30, f64::INFINITY, f64::NAN] {
        assert!(matches!(run(scale, 0), (None, ..=4)), "{scale:e}");
    }
    // Below 2^-80 and not 0; and after a stationary start (squared speeds of exactly 0, as
    // at a stop) only once the first segment that moves is met.
    assert!(matches!(run(1e-30, 0), (None, ..=4)));
    assert!(matches!(run(1e-30, 40), (None, 41..=44)));
    // A stationary start on a unit curve is measured as it is.
    let (stationary, asked) = run(1.0, 40);
    assert_eq!((stationary.map(|c| c.1), asked), (Some(100), 100));
    // At a scale, only NaN gives up.
    let cut = cut(3, |_| SpeedQuartic([1e30; 5]), 1.0, 0.0..=f64::INFINITY).unwrap();
    assert!(cut.is_some());
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(100))]
    /// Random smooth curves at accuracies over twelve decades: the estimates spent stay
    /// within the budget, and the pieces tile every segment in order.
    #[test]
    fn the_budget_is_never_overspent(
        points in proptest::collection::vec((-10.0f64..10.0, -10.0f64..10.0, -1.0f64..1.0), 2..40),
        decades in 0.0f64..12.0,
    ) {
        use proptest::prelude::*;
        let d: Vec<DVec3> = points.iter().map(|&(x, y, z)| DVec3::new(x, y, z)).collect();
        let curve = UniformBSpline::fit(&d).unwrap();
        let quartics: Vec<SpeedQuartic> = curve.segments().iter().map(SpeedQuartic::new).collect();
        let accuracy = 10f64.powf(-decades);
        let c = settled(&quartics, accuracy);
        // Pieces at the depth limit are kept whatever they spend.
        let limited = c.pieces.windows(2).any(|w| w[1].u0 - w[0].u0 <= 2f64.powi(-(MAX_DEPTH as i32)));
        prop_assert!(limited || c.budget.spent <= 0.5 * accuracy * (1.0 + 1e-12),
            "{:e} spent of {:e}", c.budget.spent, 0.5 * accuracy);
        prop_assert_eq!(c.seg_first.len(), quartics.len());
        for (seg, &first) in c.seg_first.iter().enumerate() {
            prop_assert_eq!(c.pieces[first as usize].u0, seg as f64);
        }
        prop_assert!(c.pieces.windows(2).all(|w| w[0].u0 < w[1].u0 && w[0].s0 <= w[1].s0));
    }
}
