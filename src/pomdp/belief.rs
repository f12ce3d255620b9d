//! Beliefs as weighted particle sets, and the particle filter that updates them.

use crate::pomdp::error::PomdpError;
use crate::pomdp::model::Pomdp;
use crate::rng::SimRng;
use serde::Serialize;
use std::sync::Arc;

/// A belief: states with non-negative weights (not necessarily normalised).
///
/// Weights that are negative, NaN or infinite are treated as zero by every method.
#[derive(Clone, Debug, PartialEq)]
pub struct WeightedParticles<S> {
    particles: Vec<S>,
    weights: Vec<f64>,
}

#[inline]
fn clean(w: f64) -> f64 {
    if w.is_finite() && w > 0.0 { w } else { 0.0 }
}

impl<S> Default for WeightedParticles<S> {
    fn default() -> Self {
        Self {
            particles: Vec::new(),
            weights: Vec::new(),
        }
    }
}

impl<S> WeightedParticles<S> {
    /// Particles with the given weights; error if the lengths differ.
    pub fn new(particles: Vec<S>, weights: Vec<f64>) -> Result<Self, PomdpError> {
        if particles.len() != weights.len() {
            return Err(PomdpError::LengthMismatch {
                particles: particles.len(),
                weights: weights.len(),
            });
        }
        Ok(Self { particles, weights })
    }

    /// Equally weighted particles (weight 1 each).
    pub fn uniform(particles: Vec<S>) -> Self {
        let weights = vec![1.0; particles.len()];
        Self { particles, weights }
    }

    /// `n` independent draws from `sample` (e.g. a problem's initial state), equally weighted.
    pub fn from_sampler(
        n: usize,
        rng: &mut SimRng,
        mut sample: impl FnMut(&mut SimRng) -> S,
    ) -> Self {
        Self::uniform((0..n).map(|_| sample(rng)).collect())
    }

    pub fn len(&self) -> usize {
        self.particles.len()
    }

    pub fn is_empty(&self) -> bool {
        self.particles.is_empty()
    }

    pub fn particles(&self) -> &[S] {
        &self.particles
    }

    /// The raw weights as stored (possibly unnormalised).
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// `(state, normalised weight)` pairs; empty if the total weight is zero.
    pub fn iter(&self) -> impl Iterator<Item = (&S, f64)> {
        let t = self.total_weight();
        let inv = if t > 0.0 { 1.0 / t } else { 0.0 };
        self.particles
            .iter()
            .zip(&self.weights)
            .filter(move |_| inv > 0.0)
            .map(move |(s, w)| (s, clean(*w) * inv))
    }

    /// Makes this the one-particle belief {`state`} (weight 1), keeping the allocations: the
    /// same belief as `uniform(vec![state])`, for hot loops that evaluate one state at a time.
    pub(crate) fn set_single(&mut self, state: S) {
        self.particles.clear();
        self.weights.clear();
        self.push(state, 1.0);
    }

    /// Adds a particle.
    pub fn push(&mut self, state: S, weight: f64) {
        self.particles.push(state);
        self.weights.push(weight);
    }

    /// Sum of the (cleaned) weights.
    pub fn total_weight(&self) -> f64 {
        self.weights.iter().map(|w| clean(*w)).sum()
    }

    /// True if there is at least one particle of positive finite weight.
    pub fn has_mass(&self) -> bool {
        self.total_weight() > 0.0
    }

    /// Scales the weights to sum to one. Returns `false` (and leaves the weights as they
    /// were) if the total is zero.
    pub fn normalise(&mut self) -> bool {
        let t = self.total_weight();
        if !(t > 0.0) {
            return false;
        }
        for w in &mut self.weights {
            *w = clean(*w) / t;
        }
        true
    }

    /// Effective sample size `(Σw)² / Σw²`; 0 for a belief without mass.
    pub fn ess(&self) -> f64 {
        let (mut s, mut s2) = (0.0, 0.0);
        for w in &self.weights {
            let w = clean(*w);
            s += w;
            s2 += w * w;
        }
        if s2 > 0.0 { s * s / s2 } else { 0.0 }
    }

    /// `E_b[f(s)]`, or `None` for a belief without mass.
    pub fn expectation(&self, mut f: impl FnMut(&S) -> f64) -> Option<f64> {
        let t = self.total_weight();
        if !(t > 0.0) {
            return None;
        }
        let mut acc = 0.0;
        for (s, w) in self.particles.iter().zip(&self.weights) {
            let w = clean(*w);
            if w > 0.0 {
                acc += w * f(s);
            }
        }
        Some(acc / t)
    }

    /// Probability of the event `pred` under the belief (`None` without mass).
    pub fn probability(&self, mut pred: impl FnMut(&S) -> bool) -> Option<f64> {
        self.expectation(|s| if pred(s) { 1.0 } else { 0.0 })
    }

    /// One particle drawn in proportion to weight, or `None` without mass. O(n) per call;
    /// planners build a cumulative table instead (see [`CumulativeSampler`]).
    pub fn sample(&self, rng: &mut SimRng) -> Option<&S> {
        let cleaned: Vec<f64> = self.weights.iter().map(|w| clean(*w)).collect();
        rng.weighted_index(&cleaned).map(|i| &self.particles[i])
    }
}

impl<S: Clone> WeightedParticles<S> {
    /// `n` equally weighted particles by systematic (low-variance) resampling: one uniform
    /// draw, `n` evenly spaced pointers into the cumulative weights. Error without mass.
    pub fn resample(&self, n: usize, rng: &mut SimRng) -> Result<Self, PomdpError> {
        let idx = systematic_indices(&self.weights, n, rng).ok_or(PomdpError::EmptyBelief)?;
        Ok(Self::uniform(
            idx.into_iter().map(|i| self.particles[i].clone()).collect(),
        ))
    }
}

/// Indices of a systematic resample of `n` from `weights`; `None` without mass.
pub(crate) fn systematic_indices(
    weights: &[f64],
    n: usize,
    rng: &mut SimRng,
) -> Option<Vec<usize>> {
    let total: f64 = weights.iter().map(|w| clean(*w)).sum();
    if !(total > 0.0) {
        return None;
    }
    let step = total / n.max(1) as f64;
    let mut u = rng.next_f64() * step;
    let mut out = Vec::with_capacity(n);
    let mut i = 0;
    let mut cum = clean(weights[0]);
    let last = weights.iter().rposition(|w| clean(*w) > 0.0).unwrap_or(0);
    for _ in 0..n {
        while u >= cum && i < last {
            i += 1;
            cum += clean(weights[i]);
        }
        out.push(i);
        u += step;
    }
    Some(out)
}

/// O(log n) weighted draws from a fixed particle set (cumulative weights + binary search).
#[derive(Clone, Debug, Default)]
pub struct CumulativeSampler {
    cum: Vec<f64>,
}

impl CumulativeSampler {
    /// `None` if the weights have no mass.
    pub fn new(weights: &[f64]) -> Option<Self> {
        let mut cum = Vec::with_capacity(weights.len());
        let mut acc = 0.0;
        for w in weights {
            acc += clean(*w);
            cum.push(acc);
        }
        if acc > 0.0 { Some(Self { cum }) } else { None }
    }

    /// An index drawn in proportion to weight (never one of zero weight).
    #[inline]
    pub fn draw(&self, rng: &mut SimRng) -> usize {
        self.index_at(rng.next_f64())
    }

    /// The index whose cumulative-weight interval contains `u · total` (`u` in `[0, 1)`;
    /// values outside are clamped). A uniform `u` gives a weighted draw; an evenly spread
    /// sequence of `u`s gives a stratified sample of the weights.
    #[inline]
    pub fn index_at(&self, u: f64) -> usize {
        let total = self.cum.last().copied().unwrap_or(0.0);
        let x = u.clamp(0.0, 1.0) * total;
        let i = self.cum.partition_point(|c| *c <= x);
        i.min(self.cum.len().saturating_sub(1))
    }
}

/// A perturbation of one particle (see [`Reinvigoration::Perturb`]).
pub type Perturbation<S> = Arc<dyn Fn(&S, &mut SimRng) -> S + Send + Sync>;

/// How the filter recovers when no particle explains an observation (belief depletion).
pub enum Reinvigoration<P: Pomdp> {
    /// Fresh states from `initial_state`, pushed through the action and weighted (or
    /// rejected) against the observation. Forgets the history: right for problems whose
    /// hidden state does not drift, crude otherwise.
    Prior,
    /// A user perturbation of each propagated particle (e.g. a small random move, or a
    /// redraw of the latent part only), then weighted against the observation; falls back
    /// to [`Reinvigoration::Prior`] if that also fails.
    Perturb(Perturbation<P::State>),
}

impl<P: Pomdp> Clone for Reinvigoration<P> {
    fn clone(&self) -> Self {
        match self {
            Self::Prior => Self::Prior,
            Self::Perturb(f) => Self::Perturb(f.clone()),
        }
    }
}

impl<P: Pomdp> std::fmt::Debug for Reinvigoration<P> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Prior => "Prior",
            Self::Perturb(_) => "Perturb(..)",
        })
    }
}

/// How the filter weighs propagated particles against an observation, chosen by the user.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum FilterMethod {
    /// Weight each propagated particle by [`Pomdp::observation_likelihood`]. The problem
    /// must give it: an update on a problem that returns `None` is an
    /// [`PomdpError::InvalidConfig`] error, never a silent switch to rejection.
    Importance,
    /// Keep the propagated particles whose sampled observation equals the real one. Needs
    /// only the generative model; costly (and depletes often) when observations are many.
    Rejection,
    /// `Importance` if the problem gives a likelihood for one probe particle, else
    /// `Rejection`. Hazard: assumes likelihoods are all-or-nothing per problem; a problem
    /// that gives them for some states only is filtered by whichever the probe drew.
    Detect,
}

/// Which update the filter used.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum UpdateMethod {
    /// Weighted by `observation_likelihood`.
    Importance,
    /// Kept only propagated particles whose sampled observation equalled the real one.
    Rejection,
}

/// What a belief update did; nothing in it is an error.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct UpdateReport {
    pub method: UpdateMethod,
    /// No particle explained the observation; the belief was rebuilt (see [`Reinvigoration`]).
    pub reinvigorated: bool,
    /// Even reinvigoration found no state explaining the observation: the belief is the
    /// propagated prediction, ignoring the observation.
    pub observation_ignored: bool,
    /// Effective sample size after weighting, before any resampling.
    pub ess: f64,
    /// The weighted set was resampled to equal weights.
    pub resampled: bool,
    /// Rejection: proposals tried and accepted.
    pub proposals: usize,
    pub accepted: usize,
    /// Particles in the returned belief.
    pub particles: usize,
}

/// A bootstrap particle filter: importance weighting or rejection sampling, as
/// [`ParticleFilter::method`] says.
#[derive(Clone, Debug)]
pub struct ParticleFilter {
    /// Particles kept after resampling / rejection.
    pub n_particles: usize,
    pub method: FilterMethod,
    /// Resample (systematic) when ESS < this fraction of the particle count. 1.0: always.
    pub resample_below_ess_fraction: f64,
    /// Rejection: proposals tried per wanted particle before giving up.
    pub max_proposals_per_particle: usize,
}

impl Default for ParticleFilter {
    fn default() -> Self {
        Self {
            n_particles: 1000,
            method: FilterMethod::Importance,
            resample_below_ess_fraction: 0.5,
            max_proposals_per_particle: 20,
        }
    }
}

impl ParticleFilter {
    /// `n_particles` particles, updated by `method`; the other settings as `Default`.
    pub fn new(n_particles: usize, method: FilterMethod) -> Self {
        Self {
            n_particles,
            method,
            ..Self::default()
        }
    }

    /// The initial belief: `n_particles` draws from `initial_state`.
    pub fn initial_belief<P: Pomdp>(
        &self,
        problem: &P,
        rng: &mut SimRng,
    ) -> WeightedParticles<P::State> {
        WeightedParticles::from_sampler(self.n_particles.max(1), rng, |r| problem.initial_state(r))
    }

    /// `b' ∝ Z(o|s,a,s') T(s'|s,a) b(s)` with reinvigoration from the prior on depletion.
    pub fn update<P: Pomdp>(
        &self,
        problem: &P,
        belief: &WeightedParticles<P::State>,
        action: &P::Action,
        observation: &P::Observation,
        rng: &mut SimRng,
    ) -> Result<(WeightedParticles<P::State>, UpdateReport), PomdpError> {
        self.update_with(
            problem,
            belief,
            action,
            observation,
            &Reinvigoration::Prior,
            rng,
        )
    }

    /// As [`ParticleFilter::update`], choosing how to recover from depletion.
    ///
    /// Errors if `belief` has no mass ([`PomdpError::EmptyBelief`]), or if the method is
    /// [`FilterMethod::Importance`] and the problem gives no likelihood
    /// ([`PomdpError::InvalidConfig`]); a belief that the observation depletes is rebuilt
    /// and reported in [`UpdateReport::reinvigorated`].
    pub fn update_with<P: Pomdp>(
        &self,
        problem: &P,
        belief: &WeightedParticles<P::State>,
        action: &P::Action,
        observation: &P::Observation,
        reinvigoration: &Reinvigoration<P>,
        rng: &mut SimRng,
    ) -> Result<(WeightedParticles<P::State>, UpdateReport), PomdpError> {
        if self.n_particles == 0 {
            return Err(PomdpError::InvalidConfig(
                "ParticleFilter::n_particles must be > 0".into(),
            ));
        }
        let sampler = CumulativeSampler::new(belief.weights()).ok_or(PomdpError::EmptyBelief)?;
        // A probe particle, on forked streams (so the filter's own draws are the same
        // whichever method runs): `Detect` decides by it, `Importance` checks the problem
        // gives a likelihood at all.
        let importance = match self.method {
            FilterMethod::Rejection => false,
            method => {
                let probe = &belief.particles()[sampler.draw(&mut rng.fork(0x11))];
                let probe_next = problem.step(probe, action, &mut rng.fork(0x12)).next_state;
                let given = problem
                    .observation_likelihood(probe, action, &probe_next, observation)
                    .is_some();
                if method == FilterMethod::Importance && !given {
                    return Err(PomdpError::InvalidConfig(
                        "FilterMethod::Importance, but the problem gives no \
                         observation_likelihood: implement it or use FilterMethod::Rejection"
                            .into(),
                    ));
                }
                given
            }
        };

        let attempt = |b: &WeightedParticles<P::State>, rng: &mut SimRng| {
            if importance {
                self.importance(problem, b, action, observation, rng)
            } else {
                self.rejection(problem, b, action, observation, rng)
            }
        };
        let (out, mut report) = attempt(belief, rng);
        if out.has_mass() {
            return Ok(self.finish(out, report, rng));
        }
        // Depleted. Perturbation first (if given), then the prior.
        if let Reinvigoration::Perturb(f) = reinvigoration {
            let perturbed = WeightedParticles::new(
                belief.particles().iter().map(|s| f(s, rng)).collect(),
                belief.weights().to_vec(),
            )?;
            let (out, r) = attempt(&perturbed, rng);
            if out.has_mass() {
                report = r;
                report.reinvigorated = true;
                return Ok(self.finish(out, report, rng));
            }
        }
        let prior = self.initial_belief(problem, rng);
        let (out, r) = attempt(&prior, rng);
        if out.has_mass() {
            report = r;
            report.reinvigorated = true;
            return Ok(self.finish(out, report, rng));
        }
        // Nothing explains the observation: predict without it.
        let predicted = WeightedParticles::uniform(
            prior
                .particles()
                .iter()
                .map(|s| problem.step(s, action, rng).next_state)
                .collect(),
        );
        report.reinvigorated = true;
        report.observation_ignored = true;
        report.ess = predicted.ess();
        report.particles = predicted.len();
        report.resampled = false;
        Ok((predicted, report))
    }

    fn finish<S: Clone>(
        &self,
        mut out: WeightedParticles<S>,
        mut report: UpdateReport,
        rng: &mut SimRng,
    ) -> (WeightedParticles<S>, UpdateReport) {
        report.ess = out.ess();
        let threshold = self.resample_below_ess_fraction * self.n_particles as f64;
        if report.method == UpdateMethod::Importance
            && (report.ess < threshold || out.len() != self.n_particles)
        {
            if let Ok(r) = out.resample(self.n_particles, rng) {
                out = r;
                report.resampled = true;
            }
        } else {
            out.normalise();
        }
        report.particles = out.len();
        (out, report)
    }

    fn importance<P: Pomdp>(
        &self,
        problem: &P,
        belief: &WeightedParticles<P::State>,
        action: &P::Action,
        observation: &P::Observation,
        rng: &mut SimRng,
    ) -> (WeightedParticles<P::State>, UpdateReport) {
        let mut out = WeightedParticles::default();
        for (s, w) in belief.particles().iter().zip(belief.weights()) {
            let w = clean(*w);
            if w <= 0.0 {
                continue;
            }
            let next = problem.step(s, action, rng).next_state;
            let z = problem
                .observation_likelihood(s, action, &next, observation)
                .unwrap_or(0.0);
            out.push(next, w * clean(z));
        }
        let report = UpdateReport {
            method: UpdateMethod::Importance,
            reinvigorated: false,
            observation_ignored: false,
            ess: out.ess(),
            resampled: false,
            proposals: 0,
            accepted: 0,
            particles: out.len(),
        };
        (out, report)
    }

    fn rejection<P: Pomdp>(
        &self,
        problem: &P,
        belief: &WeightedParticles<P::State>,
        action: &P::Action,
        observation: &P::Observation,
        rng: &mut SimRng,
    ) -> (WeightedParticles<P::State>, UpdateReport) {
        let mut out = Vec::with_capacity(self.n_particles);
        let max = self
            .n_particles
            .saturating_mul(self.max_proposals_per_particle.max(1));
        let mut proposals = 0;
        if let Some(sampler) = CumulativeSampler::new(belief.weights()) {
            while out.len() < self.n_particles && proposals < max {
                proposals += 1;
                let s = &belief.particles()[sampler.draw(rng)];
                let st = problem.step(s, action, rng);
                if st.observation == *observation {
                    out.push(st.next_state);
                }
            }
        }
        let accepted = out.len();
        // Too few accepted: top up by resampling the accepted ones (duplicates).
        if accepted > 0 && accepted < self.n_particles {
            for i in 0..self.n_particles - accepted {
                let s = out[i % accepted].clone();
                out.push(s);
            }
        }
        let out = WeightedParticles::uniform(out);
        let report = UpdateReport {
            method: UpdateMethod::Rejection,
            reinvigorated: false,
            observation_ignored: false,
            ess: accepted as f64,
            resampled: false,
            proposals,
            accepted,
            particles: out.len(),
        };
        (out, report)
    }
}
