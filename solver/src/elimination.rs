//! The elimination of one unknown: the sheared conics, their resultant's real-root
//! structure, the candidates it gives, and the certificate's bookkeeping (which
//! accepted point accounts for which root of the resultant).

use crate::few::Few;
use crate::polish::{copy_of_double, same, tangency, Found};
use crate::resultant::{resultant, resultant_extended, Poly};
use crate::univariate::{horner, horner_extended, horner_with_scale, isolate, quadratic_roots, Isolation};
use crate::{Quadratic, Root};
/// `|R|` below this fraction of its rounding scale: the sign of `R` is unknown.
pub(crate) const ROUNDING: f64 = 1e-12;
/// The same in double-double arithmetic (rounding below about `1e-30` of the scale).
pub(crate) const EXTENDED_ROUNDING: f64 = 1e-26;

/// Where an accepted point lies in the root structure of an elimination.
pub(crate) enum Region {
    Simple(usize),
    Cluster(usize),
    /// Where the resultant certainly has no root.
    None,
}

/// The conics in sheared coordinates `x = u + t·v, y = v` (the unknowns swapped
/// first for the second elimination), their resultant in `v` and its root structure.
pub(crate) struct Elimination {
    pub(crate) swap: bool,
    pub(crate) t: f64,
    /// The conics before the shear (swapped if `swap`).
    pub(crate) base: (Quadratic, Quadratic),
    pub(crate) ps: Quadratic,
    pub(crate) qs: Quadratic,
    /// Magnitude scale of the resultant's coefficients.
    pub(crate) scale: Poly,
    pub(crate) degree: usize,
    pub(crate) iso: Isolation<10>,
}

impl Elimination {
    /// `None` if the resultant vanishes identically (a common component).
    pub(crate) fn new(p: &Quadratic, q: &Quadratic, swap: bool) -> Option<Elimination> {
        let (p, q) = if swap { (p.swapped(), q.swapped()) } else { (*p, *q) };
        let t = shear(&p, &q);
        let (ps, qs) = (p.sheared(t), q.sheared(t));
        let (res, scale) = resultant(&ps, &qs);
        // a coefficient is zero when it is below the rounding noise of its own computation
        let degree = (0..5).rev().find(|&k| res[k].abs() > 1e-13 * scale[k])?;
        // (the rounding scale keeps the magnitude of a coefficient taken as zero: at
        // large |u| that term is as uncertain as the rounding)
        let r = &res[..=degree];
        let iso = if degree == 0 {
            Isolation::default()
        } else {
            isolate(r, &scale, |u| horner_with_scale(r, &scale, u), ROUNDING, false)
        };
        Some(Elimination { swap, t, base: (p, q), ps, qs, scale, degree, iso })
    }

    /// The same elimination with the resultant computed in double-double arithmetic
    /// (exact shear, each coefficient to about `1e-30` of its scale), whose signs
    /// are certain down to `EXTENDED_ROUNDING` of the scale; `None` if it vanishes
    /// identically at that accuracy.
    pub(crate) fn extended(&self) -> Option<Elimination> {
        let exact = resultant_extended(&self.base.0, &self.base.1, self.t);
        let degree = (0..5).rev().find(|&k| exact[k].hi().abs() > EXTENDED_ROUNDING * self.scale[k])?;
        let rounded: Poly = std::array::from_fn(|k| exact[k].hi() + exact[k].lo());
        let r = &rounded[..=degree];
        let iso = if degree == 0 {
            Isolation::default()
        } else {
            let scale = |u: f64| horner(&self.scale, u.abs()).0;
            isolate(r, &self.scale, |u| (horner_extended(&exact[..=degree], u), scale(u)), EXTENDED_ROUNDING, false)
        };
        Some(Elimination { degree, iso, ..*self })
    }

    pub(crate) fn u_of(&self, x: f64, y: f64) -> f64 {
        let (a, b) = if self.swap { (y, x) } else { (x, y) };
        a - self.t * b
    }

    pub(crate) fn point(&self, u: f64, v: f64) -> (f64, f64) {
        let a = u + self.t * v;
        if self.swap {
            (v, a)
        } else {
            (a, v)
        }
    }

    /// `(a, b, c)` of `a v² + b v + c` for each sheared equation at `u`, and the
    /// rounding scale `|e3| + |e4 u|` of each `b`.
    pub(crate) fn in_v(&self, u: f64) -> [(f64, f64, f64, f64); 2] {
        [&self.ps, &self.qs].map(|e| {
            let c = &e.0;
            (c[5], c[3] + c[4] * u, c[0] + c[1] * u + c[2] * u * u, c[3].abs() + (c[4] * u).abs())
        })
    }

    /// The shared root `v` at a simple root `u`, from `(a₂b₁ − a₁b₂) v = a₁c₂ − a₂c₁`,
    /// if that equation is well conditioned: its left side well above the rounding
    /// of its terms (not of their computed values — at two roots sharing `u` the
    /// `b`s cancel to rounding noise and so does the equation).
    pub(crate) fn eliminant(&self, u: f64) -> Option<f64> {
        let [(a1, b1, c1, s1), (a2, b2, c2, s2)] = self.in_v(u);
        let den = a2 * b1 - a1 * b2;
        (den.abs() > 1e-6 * (a2.abs() * s1 + a1.abs() * s2)).then(|| (a1 * c2 - a2 * c1) / den)
    }

    /// Every real root `v` of both quadratics at `u`, as points.
    pub(crate) fn every_candidate(&self, u: f64, mut each: impl FnMut((f64, f64))) {
        for (a, b, c, _) in self.in_v(u) {
            for &v in quadratic_roots(a, b, c).as_slice() {
                each(self.point(u, v));
            }
        }
    }

    /// Every candidate at every root and critical point of the resultant.
    pub(crate) fn exhaust(&self, mut each: impl FnMut((f64, f64))) {
        let iso = &self.iso;
        let us = iso.simple.as_slice().iter().map(|b| b.u).chain(iso.doubtful.as_slice().iter().copied());
        for u in us.chain(iso.critical.as_slice().iter().copied()) {
            self.every_candidate(u, &mut each);
        }
    }

    pub(crate) fn region(&self, x: f64, y: f64) -> Region {
        let u = self.u_of(x, y);
        let within = |lo: f64, hi: f64| lo <= u && u <= hi;
        if let Some(i) = self.iso.simple.as_slice().iter().position(|b| within(b.lo, b.hi)) {
            Region::Simple(i)
        } else if let Some(j) = self.iso.clusters.as_slice().iter().position(|c| within(c.lo, c.hi)) {
            Region::Cluster(j)
        } else {
            Region::None
        }
    }

    /// Whether `P` or `Q` has no real point with `u` in `[lo, hi]`: the discriminant
    /// of its quadratic in `v` is negative, beyond rounding, across the interval.
    pub(crate) fn no_real_points(&self, lo: f64, hi: f64) -> bool {
        [&self.ps, &self.qs].iter().any(|e| {
            let c = &e.0;
            if c[5] == 0.0 {
                return false;
            }
            // D(u) = (c3 + c4 u)² − 4 c5 (c0 + c1 u + c2 u²), and its rounding scale
            let at = |u: f64| {
                let b = c[3] + c[4] * u;
                let s = c[3].abs() + (c[4] * u).abs();
                let r = c[0] + c[1] * u + c[2] * u * u;
                let rs = c[0].abs() + (c[1] * u).abs() + (c[2] * u * u).abs();
                b * b - 4.0 * c[5] * r + ROUNDING * (s * s + 4.0 * c[5].abs() * rs)
            };
            let (d1, d2) = (2.0 * c[3] * c[4] - 4.0 * c[5] * c[1], c[4] * c[4] - 4.0 * c[5] * c[2]);
            let vertex = -d1 / (2.0 * d2);
            let inner = d2 < 0.0 && vertex > lo && vertex < hi;
            at(lo) < 0.0 && at(hi) < 0.0 && (!inner || at(vertex) < 0.0)
        })
    }

    /// The roots among the accepted points, by region (see the module documentation,
    /// step 7), and whether they account for every real root of the resultant.
    pub(crate) fn assemble(&self, p: &Quadratic, q: &Quadratic, found: &Found) -> (Vec<Root>, bool) {
        const NONE: usize = usize::MAX;
        let iso = &self.iso;
        let points = found.points.as_slice();
        let worst = |r: &Root| r.residual[0].max(r.residual[1]);
        // the best point of each simple root (one intersection each: the others are
        // copies), and the cluster of each point
        let mut simple = [NONE; 4];
        let mut cluster_of = [NONE; 8];
        for (i, r) in points.iter().enumerate() {
            match self.region(r.x, r.y) {
                Region::Simple(b) => {
                    if simple[b] == NONE || worst(r) < worst(&points[simple[b]]) {
                        simple[b] = i;
                    }
                }
                Region::Cluster(j) => cluster_of[i] = j,
                Region::None => {}
            }
        }
        let mut certified = !iso.unsure && !found.overflow;
        let mut roots = Vec::with_capacity(4);
        for &i in &simple[..iso.simple.len] {
            match i {
                NONE => certified = false,
                i => roots.push(Root { multiple: false, ..points[i] }),
            }
        }
        for (j, c) in iso.clusters.as_slice().iter().enumerate() {
            let first = roots.len();
            // a near-tangential point is refined to a double root where there is one
            // (then it counts twice); else it is a simple root sharing its abscissa —
            // or a copy of a double root on a sliver of near osculation
            let refined = |r: &Root| match (!r.multiple).then(|| tangency(p, q, r)).flatten() {
                Some(t) => Root { multiple: true, ..t },
                None => *r,
            };
            let mut here: Few<Root, 8> = Few::new();
            points.iter().enumerate().filter(|&(i, _)| cluster_of[i] == j).for_each(|(_, r)| here.push(refined(r)));
            // double roots first, so that they absorb their copies
            here.items[..here.len].sort_by_key(|r| !r.multiple);
            for r in here.as_slice() {
                match roots[first..].iter_mut().find(|s| same(s, r) || copy_of_double(s, r)) {
                    // a double root refined is exact to rounding: keep the first copy
                    Some(s) if !s.multiple && (r.multiple || worst(r) < worst(s)) => *s = *r,
                    Some(_) => {}
                    None => roots.push(*r),
                }
            }
            let count: usize = roots[first..].iter().map(|r| if r.multiple { 2 } else { 1 }).sum();
            if (count % 2 == 1) != c.odd || (count == 0 && !self.no_real_points(c.lo, c.hi)) {
                certified = false;
            }
        }
        (roots, certified)
    }
}

/// The shear `t` from a short list that maximises the smaller relative `v²`
/// coefficient of the two sheared equations (0 unless another is clearly better).
pub(crate) fn shear(p: &Quadratic, q: &Quadratic) -> f64 {
    let shears = [0.0, 0.414_213_562_373_095_1, -0.732_050_807_568_877_2, 1.236_067_977_499_79, -1.618_033_988_749_895];
    let mut best = (f64::NEG_INFINITY, 0.0);
    for &t in &shears {
        let mut score = f64::INFINITY;
        for e in [p, q] {
            if e.degree() == 2 {
                let a = e.sheared(t);
                score = score.min(a.0[5].abs() / a.max_abs().max(f64::MIN_POSITIVE));
            }
        }
        if score > best.0 * 1.5 {
            best = (score, t);
        }
    }
    best.1
}
