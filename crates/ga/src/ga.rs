//! The genetic algorithm (paper §3, Algorithm 1).

use std::sync::Arc;

use gadrl_core::{
    fitness_serde, AsyncOptimizer, Candidate, ConfigError, Encoding, Genome, Hyperparams,
    Optimizer, OptimizerConfig, OptimizerContext, OptimizerError, Scored, SearchSpace,
};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::common::{initial_genomes, load_state, save_state, seeded_rng};
use crate::must_beat::update_best;
use crate::operators::{
    cumulative, flip_mutation, random_genome, ranked_slots, select, slot_probabilities,
    uniform_crossover,
};

/// How children enter the population.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Scheme {
    /// The original code: each generation breeds `children_per_generation` children; each
    /// replaces the current worst member only if strictly fitter. The best is never lost.
    #[default]
    SteadyState,
    /// The paper's wording: children replace the population, the `elites` best carried over.
    Generational,
    /// Steady state without generations, for clusters: a candidate is asked whenever an
    /// evaluation slot frees — the initial random genomes first, then children bred from the
    /// results so far (a random genome while fewer than two have arrived) — and the first
    /// `population` results form the population; each later one replaces the current worst
    /// as soon as it arrives, if strictly fitter. The same budget as `steady_state`
    /// (population + generations × children). Exact pruning still holds: a child is bounded
    /// by the worst of the full population when it is asked, and the worst only improves.
    /// What is bred from what depends on the order results arrive in (recorded, so a resume
    /// continues exactly).
    SteadyStateAsync,
}

/// The GA's settings (`optimizer = { type = "ga", ... }`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GaConfig {
    /// `steady_state` (default) or `generational`.
    pub scheme: Scheme,
    /// Population size (the paper: 30).
    pub population: usize,
    /// Generations (the paper: 30). Steady state: breeding rounds after the initial
    /// population (30 × 30 → 30 + 300 evaluations); generational: populations including the
    /// initial one (30 × 30 → up to 900).
    pub generations: usize,
    /// Linear ranking's selective pressure SP in [1, 2] (the best is SP / (2 − SP) times as
    /// likely as the worst).
    pub selective_pressure: f64,
    /// Probability that a pair is crossed over (else the children copy the parents).
    pub crossover_rate: f64,
    /// Per-bit flip probability (the paper: 0.1).
    pub mutation_rate: f64,
    /// Children per steady-state generation (5 pairs → 10).
    pub children_per_generation: usize,
    /// Members carried over unchanged by the generational scheme.
    pub elites: usize,
    /// Exact pruning (both steady states): a child's training stops once it can no longer
    /// beat the current worst. Changes no result, saves epochs.
    pub prune: bool,
    /// A budget instead of a shape (both steady states): the GA runs exactly this many
    /// evaluations, its population, generations and children per generation chosen by
    /// [`GaShape::for_budget`], so leave those three out. The paper's 30 × 30 (330
    /// evaluations) is the paper's shape, not a rule.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub evaluations: Option<usize>,
}

/// A steady-state GA's shape: the initial population, then `generations` rounds of
/// `children` each; `population + generations × children` evaluations in all.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GaShape {
    /// The initial population (and the population size).
    pub population: usize,
    /// Breeding rounds after it.
    pub generations: usize,
    /// Children per round.
    pub children: usize,
}

impl GaShape {
    /// The shape for a budget of `evaluations` (at least 4), measured on modelled tunes.
    ///
    /// The population aims at `P* = max(6, round(0.6 √N))`, a round breeds
    /// `C = max(2, round(P* / 3))` children (a third of the population, as the paper's 10 of
    /// 30), there are `G = max(1, ⌊(N − P*) / C⌋)` rounds, and the population takes the rest,
    /// `P = N − G·C`, so the budget is met exactly: 30, 50 and 100 evaluations give
    /// 6 + 12 × 2, 6 + 22 × 2 and 6 + 47 × 2; 330 give 14 + 79 × 4 (the paper's 30 × 30 is
    /// its own choice, not this rule's).
    ///
    /// Why small: the crate's `budget_shapes` example tunes modelled "epochs to the target"
    /// (a smooth model, a plateau where few sets reach the target, the plateau with 6 epochs
    /// of seed noise) over 200 tune seeds with populations of 4 to 30. With
    /// `graded_epochs`, populations of 4–6 chose the best sets at 30, 50 and 100 evaluations
    /// (at 50 on the plateau: mean 20.8 epochs [20.0, 21.6] and 175 of 200 tunes reaching
    /// the target with 6, against 23.6 [22.7, 24.4] and 144 with 14 and 26.9 [26.2, 27.6]
    /// and 98 with 30); with the paper's fitness no shape was better than another. The
    /// models have one optimum; a landscape with several may want more, which is why the
    /// population grows with √N past 100 evaluations. Each round is a batch of `C`
    /// evaluations run in parallel, so on many slots use `steady_state_async`, which fills
    /// every free slot whatever the shape.
    pub fn for_budget(evaluations: usize) -> GaShape {
        let target = ((0.6 * (evaluations as f64).sqrt()).round() as usize).max(6);
        GaShape::around(evaluations, target)
    }

    /// The shape of exactly `evaluations` (at least 4) whose population is about `target`:
    /// the rule of [`GaShape::for_budget`] with another `P*`.
    pub fn around(evaluations: usize, target: usize) -> GaShape {
        let n = evaluations.max(4);
        let target = target.clamp(2, n);
        let children = ((target as f64 / 3.0).round() as usize).max(2);
        let generations = ((n - target) / children).max(1);
        GaShape {
            population: n - generations * children,
            generations,
            children,
        }
    }
}

impl Default for GaConfig {
    fn default() -> Self {
        Self {
            scheme: Scheme::SteadyState,
            population: 30,
            generations: 30,
            selective_pressure: 1.5,
            crossover_rate: 1.0,
            mutation_rate: 0.1,
            children_per_generation: 10,
            elites: 1,
            prune: true,
            evaluations: None,
        }
    }
}

impl GaConfig {
    /// This config with `evaluations` turned into its shape ([`GaShape::for_budget`]); as
    /// it is without one.
    pub fn sized(&self) -> GaConfig {
        match self.evaluations {
            Some(n) => {
                let shape = GaShape::for_budget(n);
                GaConfig {
                    population: shape.population,
                    generations: shape.generations,
                    children_per_generation: shape.children,
                    evaluations: None,
                    ..self.clone()
                }
            }
            None => self.clone(),
        }
    }

    /// `evaluations` is given alone, on a steady-state scheme, and is at least 4.
    fn check_budget(&self) -> Result<(), ConfigError> {
        let Some(n) = self.evaluations else {
            return Ok(());
        };
        let shape = GaConfig::default();
        if self.population != shape.population
            || self.generations != shape.generations
            || self.children_per_generation != shape.children_per_generation
        {
            return Err(ConfigError::new(
                "evaluations",
                "chooses population, generations and children_per_generation itself; give \
                 either evaluations or those",
            ));
        }
        if self.scheme == Scheme::Generational {
            return Err(ConfigError::new(
                "evaluations",
                "sizes the steady-state schemes; the generational scheme takes population and \
                 generations",
            ));
        }
        if n < 4 {
            return Err(ConfigError::new(
                "evaluations",
                format!("must be at least 4, got {n}"),
            ));
        }
        ConfigError::count("evaluations", n as u64, crate::MAX_EVALUATIONS)
    }

    fn breeding_rounds(&self) -> usize {
        match self.scheme {
            Scheme::SteadyState | Scheme::SteadyStateAsync => self.generations,
            Scheme::Generational => self.generations.saturating_sub(1),
        }
    }

    fn children_per_round(&self) -> usize {
        match self.scheme {
            Scheme::SteadyState | Scheme::SteadyStateAsync => self.children_per_generation,
            Scheme::Generational => self.population - self.elites,
        }
    }
}

fn unit_interval(path: &str, v: f64) -> Result<(), ConfigError> {
    if (0.0..=1.0).contains(&v) {
        Ok(())
    } else {
        Err(ConfigError::new(
            path,
            format!("must be a probability in [0, 1], got {v}"),
        ))
    }
}

#[typetag::serde(name = "ga")]
impl OptimizerConfig for GaConfig {
    fn build(&self, context: &OptimizerContext) -> Result<Box<dyn Optimizer>, OptimizerError> {
        self.validate()?;
        let sized = self.sized();
        let initial = initial_genomes(
            context.encoding.as_ref(),
            &context.initial,
            sized.population,
            "the population",
        )?;
        Ok(Box::new(
            Ga::new(sized, context.encoding.clone(), context.seed).with_initial(initial),
        ))
    }

    fn validate(&self) -> Result<(), ConfigError> {
        self.check_budget()?;
        let sized = self.sized();
        sized.validate_shape()
    }

    fn max_candidates(&self, _space: &SearchSpace) -> Option<u64> {
        let c = self.sized();
        Some((c.population + c.breeding_rounds() * c.children_per_round()) as u64)
    }
}

impl GaConfig {
    /// The checks of a shape (after [`GaConfig::sized`]).
    fn validate_shape(&self) -> Result<(), ConfigError> {
        if self.population < 2 {
            return Err(ConfigError::new(
                "population",
                format!("must be at least 2, got {}", self.population),
            ));
        }
        ConfigError::count("population", self.population as u64, crate::MAX_BATCH)?;
        ConfigError::count(
            "generations",
            self.generations as u64,
            crate::MAX_EVALUATIONS,
        )?;
        ConfigError::count(
            "children_per_generation",
            self.children_per_generation as u64,
            crate::MAX_BATCH,
        )?;
        let total = (self.population as u64).saturating_add(
            (self.breeding_rounds() as u64).saturating_mul(self.children_per_round() as u64),
        );
        if total > crate::MAX_EVALUATIONS {
            return Err(ConfigError::new(
                "generations",
                format!(
                    "{total} evaluations in all; at most {}",
                    crate::MAX_EVALUATIONS
                ),
            ));
        }
        if !(1.0..=2.0).contains(&self.selective_pressure) {
            return Err(ConfigError::new(
                "selective_pressure",
                format!("must be in [1, 2], got {}", self.selective_pressure),
            ));
        }
        unit_interval("crossover_rate", self.crossover_rate)?;
        unit_interval("mutation_rate", self.mutation_rate)?;
        if self.elites >= self.population {
            return Err(ConfigError::new(
                "elites",
                format!(
                    "must be below the population ({}), got {}",
                    self.population, self.elites
                ),
            ));
        }
        Ok(())
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Member {
    index: u64,
    genome: Genome,
    hyperparams: Hyperparams,
    #[serde(with = "fitness_serde")]
    fitness: f64,
}

/// Everything the GA carries between batches; its checkpoint.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct GaState {
    rng: ChaCha8Rng,
    next_index: u64,
    /// Breeding rounds told so far.
    rounds_done: usize,
    population: Vec<Member>,
    /// The last ask, until told (asynchronous: every candidate asked and not yet told).
    pending: Vec<Candidate>,
    best: Option<Scored>,
}

/// The genetic algorithm of the paper, as an ask/tell [`Optimizer`].
#[derive(Debug)]
pub struct Ga {
    config: GaConfig,
    encoding: Arc<dyn Encoding>,
    /// The first members of the initial population ([`OptimizerContext::initial`]).
    initial: Vec<Genome>,
    state: GaState,
}

impl Ga {
    /// A GA over `encoding`'s genomes, its RNG seeded from `seed`.
    pub fn new(config: GaConfig, encoding: Arc<dyn Encoding>, seed: u64) -> Self {
        Self {
            config,
            encoding,
            initial: Vec::new(),
            state: GaState {
                rng: seeded_rng(seed, "ga"),
                next_index: 0,
                rounds_done: 0,
                population: Vec::new(),
                pending: Vec::new(),
                best: None,
            },
        }
    }

    /// This GA with `genomes` as the first members of its initial population (in place of
    /// as many random ones; the others are the random genomes it would draw without them).
    pub fn with_initial(mut self, genomes: Vec<Genome>) -> Self {
        self.initial = genomes;
        self
    }

    fn candidate(
        &mut self,
        genome: Genome,
        must_beat: Option<f64>,
    ) -> Result<Candidate, OptimizerError> {
        let hyperparams = self.encoding.decode(&genome)?;
        let index = self.state.next_index;
        self.state.next_index += 1;
        Ok(Candidate {
            index,
            genome: Some(genome),
            hyperparams,
            must_beat,
        })
    }

    /// `n` children by ranking selection, uniform crossover and flip mutation.
    fn breed(&mut self, n: usize) -> Vec<Genome> {
        let fitness: Vec<f64> = self.state.population.iter().map(|m| m.fitness).collect();
        let cum = cumulative(&slot_probabilities(
            &fitness,
            self.config.selective_pressure,
        ));
        let len = self.encoding.genome_len();
        let rng = &mut self.state.rng;
        let mut children = Vec::with_capacity(n + 1);
        while children.len() < n {
            let a = &self.state.population[select(rng, &cum)].genome;
            let b = &self.state.population[select(rng, &cum)].genome;
            // Identical parents would only breed clones: both are replaced by random genomes
            // (as the original code).
            let (a, b) = if a == b {
                (random_genome(rng, len), random_genome(rng, len))
            } else {
                (a.clone(), b.clone())
            };
            let (mut c1, mut c2) = if rng.gen_bool(self.config.crossover_rate) {
                uniform_crossover(rng, &a, &b)
            } else {
                (a, b)
            };
            flip_mutation(rng, &mut c1, self.config.mutation_rate);
            flip_mutation(rng, &mut c2, self.config.mutation_rate);
            children.push(c1);
            children.push(c2);
        }
        children.truncate(n);
        children
    }

    /// The steady state's pruning bound: the current worst member's fitness.
    fn must_beat(&self) -> Option<f64> {
        let steady = matches!(
            self.config.scheme,
            Scheme::SteadyState | Scheme::SteadyStateAsync
        );
        (steady && self.config.prune).then(|| self.state.population[self.worst_slot()].fitness)
    }

    /// A child takes the current worst member's place if strictly fitter.
    fn replace_worst(&mut self, child: Member) {
        let worst = self.worst_slot();
        if child.fitness > self.state.population[worst].fitness {
            self.state.population[worst] = child;
        }
    }

    fn total_evaluations(&self) -> u64 {
        (self.config.population + self.config.breeding_rounds() * self.config.children_per_round())
            as u64
    }

    fn worst_slot(&self) -> usize {
        ranked_slots(
            &self
                .state
                .population
                .iter()
                .map(|m| m.fitness)
                .collect::<Vec<_>>(),
        )[0]
    }
}

impl Optimizer for Ga {
    fn ask(&mut self) -> Result<Vec<Candidate>, OptimizerError> {
        if self.config.scheme == Scheme::SteadyStateAsync {
            return Err(OptimizerError::State(
                "scheme steady_state_async is driven by ask_more/tell_one".into(),
            ));
        }
        if !self.state.pending.is_empty() {
            return Ok(self.state.pending.clone());
        }
        let batch = if self.state.population.is_empty() {
            let len = self.encoding.genome_len();
            let mut genomes: Vec<Genome> = (0..self.config.population)
                .map(|_| random_genome(&mut self.state.rng, len))
                .collect();
            for (slot, g) in genomes.iter_mut().zip(&self.initial) {
                *slot = g.clone();
            }
            genomes
                .into_iter()
                .map(|g| self.candidate(g, None))
                .collect::<Result<Vec<_>, _>>()?
        } else if self.state.rounds_done >= self.config.breeding_rounds() {
            Vec::new()
        } else {
            let must_beat = self.must_beat();
            let children = self.breed(self.config.children_per_round());
            children
                .into_iter()
                .map(|g| self.candidate(g, must_beat))
                .collect::<Result<Vec<_>, _>>()?
        };
        self.state.pending = batch.clone();
        Ok(batch)
    }

    fn tell(&mut self, fitness: &[f64]) -> Result<(), OptimizerError> {
        if self.config.scheme == Scheme::SteadyStateAsync {
            return Err(OptimizerError::State(
                "scheme steady_state_async is driven by ask_more/tell_one".into(),
            ));
        }
        if fitness.len() != self.state.pending.len() {
            return Err(OptimizerError::TellMismatch {
                asked: self.state.pending.len(),
                got: fitness.len(),
            });
        }
        let told = std::mem::take(&mut self.state.pending);
        for (c, f) in told.iter().zip(fitness) {
            update_best(&mut self.state.best, c, *f);
        }
        let members = told.into_iter().zip(fitness).map(|(c, f)| Member {
            index: c.index,
            genome: c.genome.unwrap_or_else(|| Genome::zeros(0)),
            hyperparams: c.hyperparams,
            fitness: *f,
        });
        if self.state.population.is_empty() {
            self.state.population = members.collect();
            return Ok(());
        }
        match self.config.scheme {
            Scheme::SteadyState | Scheme::SteadyStateAsync => {
                for child in members {
                    self.replace_worst(child);
                }
            }
            Scheme::Generational => {
                let mut ranked = ranked_slots(
                    &self
                        .state
                        .population
                        .iter()
                        .map(|m| m.fitness)
                        .collect::<Vec<_>>(),
                );
                ranked.reverse();
                let mut next: Vec<Member> = ranked[..self.config.elites]
                    .iter()
                    .map(|&s| self.state.population[s].clone())
                    .collect();
                next.extend(members);
                self.state.population = next;
            }
        }
        self.state.rounds_done += 1;
        Ok(())
    }

    fn best(&self) -> Option<Scored> {
        self.state.best.clone()
    }

    fn is_finished(&self) -> bool {
        if self.config.scheme == Scheme::SteadyStateAsync {
            return self.state.next_index >= self.total_evaluations()
                && self.state.pending.is_empty();
        }
        !self.state.population.is_empty()
            && self.state.pending.is_empty()
            && self.state.rounds_done >= self.config.breeding_rounds()
    }

    fn save_state(&self) -> Result<serde_json::Value, OptimizerError> {
        save_state(&self.state)
    }

    fn load_state(&mut self, state: serde_json::Value) -> Result<(), OptimizerError> {
        let state: GaState = load_state(state)?;
        if state
            .population
            .iter()
            .any(|m| m.genome.len() != self.encoding.genome_len())
        {
            return Err(OptimizerError::State(
                "the saved population has another genome length".into(),
            ));
        }
        self.state = state;
        Ok(())
    }

    fn as_async(&mut self) -> Option<&mut dyn AsyncOptimizer> {
        if self.config.scheme == Scheme::SteadyStateAsync {
            Some(self)
        } else {
            None
        }
    }

    fn population(&self) -> Vec<Scored> {
        self.state
            .population
            .iter()
            .map(|m| Scored {
                index: m.index,
                genome: Some(m.genome.clone()),
                hyperparams: m.hyperparams.clone(),
                fitness: m.fitness,
            })
            .collect()
    }
}

/// The `steady_state_async` scheme's protocol (reached through [`Optimizer::as_async`]).
impl AsyncOptimizer for Ga {
    fn ask_more(&mut self, n: usize) -> Result<Vec<Candidate>, OptimizerError> {
        if self.config.scheme != Scheme::SteadyStateAsync {
            return Err(OptimizerError::State(format!(
                "scheme {:?} is driven by ask/tell",
                self.config.scheme
            )));
        }
        let initial = self.config.population as u64;
        let mut asked = Vec::new();
        while asked.len() < n && self.state.next_index < self.total_evaluations() {
            // A random genome while there is nothing to breed from, so no slot waits.
            let candidate = if self.state.next_index < initial || self.state.population.len() < 2 {
                let mut genome = random_genome(&mut self.state.rng, self.encoding.genome_len());
                if let Some(g) = self.initial.get(self.state.next_index as usize) {
                    genome = g.clone();
                }
                self.candidate(genome, None)?
            } else {
                // A bound only against a full population: before that every result enters.
                let must_beat = if self.state.population.len() == self.config.population {
                    self.must_beat()
                } else {
                    None
                };
                let mut children = self.breed(1);
                let child = children.pop().unwrap_or_else(|| Genome::zeros(0));
                self.candidate(child, must_beat)?
            };
            self.state.pending.push(candidate.clone());
            asked.push(candidate);
        }
        Ok(asked)
    }

    fn tell_one(&mut self, index: u64, fitness: f64) -> Result<(), OptimizerError> {
        let Some(at) = self.state.pending.iter().position(|c| c.index == index) else {
            return Err(OptimizerError::State(format!(
                "candidate #{index} was not asked or was already told"
            )));
        };
        let c = self.state.pending.remove(at);
        update_best(&mut self.state.best, &c, fitness);
        let member = Member {
            index: c.index,
            genome: c.genome.unwrap_or_else(|| Genome::zeros(0)),
            hyperparams: c.hyperparams,
            fitness,
        };
        // The first `population` results to arrive fill the population; each later one
        // replaces the current worst if strictly fitter.
        if self.state.population.len() < self.config.population {
            self.state.population.push(member);
        } else {
            self.replace_worst(member);
        }
        Ok(())
    }

    fn in_flight(&self) -> Vec<Candidate> {
        if self.config.scheme == Scheme::SteadyStateAsync {
            self.state.pending.clone()
        } else {
            Vec::new()
        }
    }
}
