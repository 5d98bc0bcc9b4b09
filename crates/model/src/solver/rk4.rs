//! Classical fourth-order Runge–Kutta for fixed-size states, allocation free.

/// The stage time of an evaluation after the first: RK4 evaluates k2 and
/// k3 at the step's midpoint t + h/2 and k4 at its end t + h.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// t + h/2 (k2, k3).
    Midpoint,
    /// t + h (k4).
    End,
}

/// Scratch space for RK4 on an `N`-element state: the four slopes and the
/// stage state, in this order (C layout, so an owner that places it knows
/// where each vector lies).
#[derive(Debug, Clone)]
#[repr(C)]
pub struct Rk4<const N: usize> {
    k1: [f64; N],
    k2: [f64; N],
    k3: [f64; N],
    k4: [f64; N],
    tmp: [f64; N],
}

impl<const N: usize> Default for Rk4<N> {
    fn default() -> Self {
        Self {
            k1: [0.0; N],
            k2: [0.0; N],
            k3: [0.0; N],
            k4: [0.0; N],
            tmp: [0.0; N],
        }
    }
}

impl<const N: usize> Rk4<N> {
    /// Advance `y` from `t` to `t + h` for y' = f(t, y); `f(t, y, dy)` writes dy.
    #[inline]
    pub fn step(
        &mut self,
        mut f: impl FnMut(f64, &[f64; N], &mut [f64; N]),
        t: f64,
        h: f64,
        y: &mut [f64; N],
    ) {
        let mut k1 = [0.0; N];
        f(t, y, &mut k1);
        self.step_with_slope(f, t, h, y, &k1);
    }

    /// The same step when the caller already has the first stage
    /// `k1 = f(t, y)` (three more evaluations instead of four).
    #[inline]
    pub fn step_with_slope(
        &mut self,
        mut f: impl FnMut(f64, &[f64; N], &mut [f64; N]),
        t: f64,
        h: f64,
        y: &mut [f64; N],
        k1: &[f64; N],
    ) {
        let half = 0.5 * h;
        self.step_by_stages(
            |stage, s, ds| match stage {
                Stage::Midpoint => f(t + half, s, ds),
                Stage::End => f(t + h, s, ds),
            },
            h,
            y,
            k1,
        );
    }

    /// The same step with `f(stage, y, dy)` told which stage time it is at
    /// instead of the time: k2 and k3 share the midpoint, so a caller can
    /// compute what depends on time alone once per stage time.
    #[inline]
    pub fn step_by_stages(
        &mut self,
        f: impl FnMut(Stage, &[f64; N], &mut [f64; N]),
        h: f64,
        y: &mut [f64; N],
        k1: &[f64; N],
    ) {
        self.k1 = *k1;
        self.step_from_first_slope(f, h, y);
    }

    /// The first slope k1 = f(t, y), for the caller to write in place before
    /// [`Self::step_from_first_slope`] (no copy of it).
    #[inline]
    pub fn first_slope_mut(&mut self) -> &mut [f64; N] {
        &mut self.k1
    }

    // Indexed loops read like the textbook's formulas.
    #[allow(clippy::needless_range_loop)]
    /// [`Self::step_by_stages`] with k1 already in place
    /// ([`Self::first_slope_mut`]). Always inlined, with `f`: the step
    /// loop compiles all of it for its vector unit ([`crate::wide`]).
    #[inline(always)]
    pub fn step_from_first_slope(
        &mut self,
        mut f: impl FnMut(Stage, &[f64; N], &mut [f64; N]),
        h: f64,
        y: &mut [f64; N],
    ) {
        let half = 0.5 * h;
        for i in 0..N {
            self.tmp[i] = y[i] + half * self.k1[i];
        }
        f(Stage::Midpoint, &self.tmp, &mut self.k2);
        for i in 0..N {
            self.tmp[i] = y[i] + half * self.k2[i];
        }
        f(Stage::Midpoint, &self.tmp, &mut self.k3);
        for i in 0..N {
            self.tmp[i] = y[i] + h * self.k3[i];
        }
        f(Stage::End, &self.tmp, &mut self.k4);
        let sixth = h / 6.0;
        for i in 0..N {
            y[i] += sixth * (self.k1[i] + 2.0 * (self.k2[i] + self.k3[i]) + self.k4[i]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_for_quartic_polynomial_in_time() {
        // y' = 4t³ ⇒ y = t⁴; RK4 (Simpson's rule here) is exact for cubics.
        let mut rk = Rk4::<1>::default();
        let mut y = [0.0];
        let h = 0.25;
        for i in 0..8 {
            rk.step(|t, _, dy| dy[0] = 4.0 * t * t * t, i as f64 * h, h, &mut y);
        }
        assert!((y[0] - 16.0).abs() < 1e-12);
    }
}
