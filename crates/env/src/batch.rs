//! Many robots stepped together, across threads, into arrays the caller
//! owns (the Python `VecEnv`). Each robot is a [`Session`] (or, in 3D, a
//! [`CubeSession`]) with its own generator, so results do not depend on
//! the thread count.

use crate::config::EnvConfig;
use crate::cube_config::CubeConfig;
use crate::cube_session::CubeSession;
use crate::model::Model;
use crate::session::Session;
use rayon::prelude::*;
use srmr_lattice::draws::below;
use srmr_lattice::{stream, SimRng};
use std::sync::Arc;

/// Robots per rayon task: enough work to outweigh handing it out.
const CHUNK: usize = 16;

/// Fewer module-turns than this in a call run on the calling thread: handing
/// them to the pool, and its threads waiting between calls, costs more
/// than they take (a turn-mode call on 64 robots is 64 turns, a few
/// microseconds).
const PARALLEL_TURNS: usize = 2_048;

/// What a call writes, row `e * M + i` for module `i` of robot `e` (or row
/// `e` in turn mode), each slice the caller's: `obs` `k` bytes a row,
/// `mask` one byte per action (9, or 19 in 3D). [`Outputs::split`] cuts it
/// into each robot's part, of the same shape.
pub struct Outputs<'a> {
    pub obs: &'a mut [u8],
    pub mask: &'a mut [u8],
    /// Per module (`E * M` in both modes): the reward paid by this call.
    pub reward: &'a mut [f32],
    /// srmr's tasks have no terminal states, so always false.
    pub terminated: &'a mut [bool],
    /// The robot's episode ran its `T` steps in this call (it was reset,
    /// and `obs` is the new episode's).
    pub truncated: &'a mut [bool],
    /// The row's action (in turn mode, the acting module's) was a move that
    /// did not execute.
    pub failed: &'a mut [bool],
    /// The observations at the end of episodes that ended in this call, in
    /// `obs`'s layout (other rows untouched).
    pub final_obs: &'a mut [u8],
}

impl<'a> Outputs<'a> {
    /// Each robot's part: `per` rows of observations and flags (`M`, or 1
    /// in turn mode) and `m` of rewards.
    fn split(self, per: usize, m: usize, k: usize, actions: usize) -> Vec<Outputs<'a>> {
        let Outputs {
            obs,
            mask,
            reward,
            terminated,
            truncated,
            failed,
            final_obs,
        } = self;
        obs.chunks_mut(per * k)
            .zip(mask.chunks_mut(per * actions))
            .zip(reward.chunks_mut(m))
            .zip(terminated.chunks_mut(per))
            .zip(truncated.chunks_mut(per))
            .zip(failed.chunks_mut(per))
            .zip(final_obs.chunks_mut(per * k))
            .map(
                |((((((obs, mask), reward), terminated), truncated), failed), final_obs)| Outputs {
                    obs,
                    mask,
                    reward,
                    terminated,
                    truncated,
                    failed,
                    final_obs,
                },
            )
            .collect()
    }
}

/// `E` robots under one [`EnvConfig`] (or, `Batch<CubeSession>`, one
/// [`CubeConfig`]).
pub struct Batch<S: Model = Session> {
    config: Arc<S::Config>,
    sessions: Vec<S>,
    /// Per robot, for [`Batch::sample_actions`]: a stream apart from the
    /// turn orders', so sampling does not change them.
    samplers: Vec<SimRng>,
    /// None for one thread: the calling thread does the work (handing it to
    /// a pool thread costs more than a small batch's step).
    pool: Option<rayon::ThreadPool>,
}

impl Batch<Session> {
    /// `envs` robots, robot `e` seeded with `seed + e` (as Gymnasium seeds
    /// a vector of environments), on `threads` threads (0: one per core).
    pub fn new(
        config: EnvConfig,
        envs: usize,
        seed: u64,
        threads: usize,
    ) -> Result<Batch, rayon::ThreadPoolBuildError> {
        Batch::build(config, envs, seed, threads)
    }
}

impl Batch<CubeSession> {
    /// `envs` 3D robots, seeded and threaded as [`Batch::new`]'s.
    pub fn cubes(
        config: CubeConfig,
        envs: usize,
        seed: u64,
        threads: usize,
    ) -> Result<Batch<CubeSession>, rayon::ThreadPoolBuildError> {
        Batch::build(config, envs, seed, threads)
    }
}

impl<S: Model> Batch<S> {
    fn build(
        config: S::Config,
        envs: usize,
        seed: u64,
        threads: usize,
    ) -> Result<Batch<S>, rayon::ThreadPoolBuildError> {
        let config = Arc::new(config);
        let sessions = (0..envs)
            .map(|e| S::start(config.clone(), seed.wrapping_add(e as u64)))
            .collect();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()?;
        let pool = (pool.current_num_threads() > 1).then_some(pool);
        let mut batch = Batch {
            config,
            sessions,
            samplers: Vec::new(),
            pool,
        };
        batch.seed_samplers(seed);
        Ok(batch)
    }

    fn seed_samplers(&mut self, seed: u64) {
        self.samplers = (0..self.sessions.len())
            .map(|e| stream(seed.wrapping_add(e as u64), 1))
            .collect();
    }

    pub fn config(&self) -> &S::Config {
        &self.config
    }

    pub fn len(&self) -> usize {
        self.sessions.len()
    }

    pub fn is_empty(&self) -> bool {
        self.sessions.is_empty()
    }

    pub fn sessions(&self) -> &[S] {
        &self.sessions
    }

    /// Runs `work(e, session e, item e)` for every robot, `turns` module
    /// turns each, on the pool's threads or, for a small call, on this one.
    fn each<T: Send>(
        &mut self,
        items: Vec<T>,
        turns: usize,
        work: impl Fn(usize, &mut S, T) + Sync,
    ) {
        let sessions = &mut self.sessions;
        let pool = self
            .pool
            .as_ref()
            .filter(|_| sessions.len() * turns >= PARALLEL_TURNS);
        match pool {
            None => sessions
                .iter_mut()
                .zip(items)
                .enumerate()
                .for_each(|(e, (s, item))| work(e, s, item)),
            Some(pool) => pool.install(|| {
                sessions
                    .par_iter_mut()
                    .zip(items)
                    .enumerate()
                    .with_min_len(CHUNK)
                    .for_each(|(e, (s, item))| work(e, s, item))
            }),
        }
    }

    fn reset_any(&mut self, seed: Option<u64>, obs: &mut [u8], mask: &mut [u8]) {
        if let Some(seed) = seed {
            self.seed_samplers(seed);
        }
        let (m, k) = (S::modules_of(&self.config), S::bits_of(&self.config));
        let items: Vec<_> = obs
            .chunks_mut(m * k)
            .zip(mask.chunks_mut(m * S::ACTIONS))
            .collect();
        self.each(items, m, |e, s, (obs, mask)| {
            s.reset(seed.map(|seed| seed.wrapping_add(e as u64)));
            write_all(s, obs, mask, k);
        });
    }

    fn step_any(&mut self, actions: &[S::Action], out: Outputs<'_>) {
        let (m, k) = (S::modules_of(&self.config), S::bits_of(&self.config));
        let items: Vec<_> = out
            .split(m, m, k, S::ACTIONS)
            .into_iter()
            .zip(actions.chunks(m))
            .collect();
        self.each(items, m, |_, s, (r, actions)| {
            s.step(actions, r.failed);
            for (v, &paid) in r.reward.iter_mut().zip(s.rewards()) {
                *v = paid as f32;
            }
            r.terminated.fill(false);
            let over = s.is_over();
            r.truncated.fill(over);
            if over {
                write_observations(s, r.final_obs, k);
                s.reset(None);
            }
            write_all(s, r.obs, r.mask, k);
        });
    }

    fn turn_any(&mut self, actions: &[S::Action], agent: &mut [u32], out: Outputs<'_>) {
        let (m, k) = (S::modules_of(&self.config), S::bits_of(&self.config));
        let items: Vec<_> = out
            .split(1, m, k, S::ACTIONS)
            .into_iter()
            .zip(actions)
            .zip(agent.iter_mut())
            .collect();
        self.each(items, 1, |_, s, ((r, &action), agent)| {
            // Rewards are paid at a step's end; the rows are zeroed on the
            // turn after, and left alone between.
            let after_payment = s.at_step_start();
            let (module, failed, step_ended) = s.act(action).expect("sessions are reset when over");
            r.failed[0] = failed;
            if step_ended {
                for (v, &paid) in r.reward.iter_mut().zip(s.rewards()) {
                    *v = paid as f32;
                }
            } else if after_payment {
                r.reward.fill(0.0);
            }
            r.terminated[0] = false;
            r.truncated[0] = s.is_over();
            if s.is_over() {
                s.write_observation(module, r.final_obs);
                s.reset(None);
            }
            let next = s.current().expect("a reset session has a turn");
            *agent = next as u32;
            s.write_row(next, r.obs, r.mask);
        });
    }

    fn write_turns_any(&mut self, agent: &mut [u32], obs: &mut [u8], mask: &mut [u8]) {
        let k = S::bits_of(&self.config);
        for (e, s) in self.sessions.iter_mut().enumerate() {
            let next = s.current().expect("a reset session has a turn");
            agent[e] = next as u32;
            s.write_row(
                next,
                &mut obs[e * k..(e + 1) * k],
                &mut mask[e * S::ACTIONS..(e + 1) * S::ACTIONS],
            );
        }
    }

    fn sample_any(&mut self, mask: &[u8], actions: &mut [u8]) {
        let rows = actions.len() / self.sessions.len().max(1);
        for ((rng, mask), actions) in self
            .samplers
            .iter_mut()
            .zip(mask.chunks(rows * S::ACTIONS))
            .zip(actions.chunks_mut(rows))
        {
            // The generator's state in registers for the robot's rows,
            // where each draw loaded and stored it.
            let mut local = rng.clone();
            for (row, a) in mask.chunks_exact(S::ACTIONS).zip(actions.iter_mut()) {
                *a = pick(row, &mut local);
            }
            *rng = local;
        }
    }
}

/// The stepping methods, compiled here for each model: generic public
/// methods would be compiled in the caller's crate, where the session's
/// methods are not inlined (12% more instructions for a 2D batch).
macro_rules! stepping {
    ($s:ty) => {
        impl Batch<$s> {
            /// Resets every robot (robot `e` to `seed + e` when seeded) and
            /// writes the first observations and masks, every module's
            /// (`E * M` rows).
            pub fn reset(&mut self, seed: Option<u64>, obs: &mut [u8], mask: &mut [u8]) {
                self.reset_any(seed, obs, mask)
            }

            /// One time step of every robot: `actions[e * M + i]` is module
            /// `i` of robot `e`'s ([`Session::step`]). Robots whose episode
            /// ends are reset at once (Gymnasium's same-step autoreset).
            pub fn step(&mut self, actions: &[<$s as Model>::Action], out: Outputs<'_>) {
                self.step_any(actions, out)
            }

            /// One turn of every robot: `actions[e]` is taken by robot `e`'s
            /// current module ([`Session::act`]); then `obs`/`mask` row `e`
            /// are its next module's and `agent[e]` that module. Rewards
            /// (per module, `E * M`) are paid when a step ends; a robot
            /// whose episode ends is reset.
            pub fn turn(
                &mut self,
                actions: &[<$s as Model>::Action],
                agent: &mut [u32],
                out: Outputs<'_>,
            ) {
                self.turn_any(actions, agent, out)
            }

            /// Writes turn mode's first rows: each robot's current module,
            /// its observation and mask.
            pub fn write_turns(&mut self, agent: &mut [u32], obs: &mut [u8], mask: &mut [u8]) {
                self.write_turns_any(agent, obs, mask)
            }

            /// A uniformly random legal action among each row's mask
            /// (`mask`, a byte per action a row, as written by the last
            /// call), from each robot's own sampler. Sequential: a row is
            /// a few nanoseconds.
            pub fn sample_actions(&mut self, mask: &[u8], actions: &mut [u8]) {
                self.sample_any(mask, actions)
            }
        }
    };
}

stepping!(Session);
stepping!(CubeSession);

/// A uniformly random legal action of a mask row (NOP if none): the `k`-th
/// of its legal actions, `k` drawn below their number.
#[inline(always)]
fn pick(row: &[u8], rng: &mut SimRng) -> u8 {
    let bytes = legal_bits(row).to_le_bytes();
    let count: u32 = bytes.iter().map(|&b| u32::from(ONES[b as usize])).sum();
    if count == 0 {
        return 0;
    }
    // `rng.random_range(0..count)`'s number, inlined (`below`).
    nth_bit(bytes, below(rng, count) as usize)
}

/// Bit `a` set where byte `a` of a mask row (at most 32 bytes) is not zero:
/// eight bytes at a time, each byte's high bit set when it is not zero,
/// then the eight gathered by a multiplication (no two partial products
/// meet), where a byte at a time was a test and a shift each.
#[inline(always)]
fn legal_bits(row: &[u8]) -> u32 {
    const LOW: u64 = 0x7f7f_7f7f_7f7f_7f7f;
    let mut bits = 0;
    for (j, chunk) in row.chunks(8).enumerate() {
        let mut bytes = [0; 8];
        bytes[..chunk.len()].copy_from_slice(chunk);
        let x = u64::from_le_bytes(bytes);
        let nonzero = ((x & LOW).wrapping_add(LOW) | x) & !LOW;
        let gathered = (nonzero >> 7).wrapping_mul(0x0102_0408_1020_4080) >> 56;
        bits |= (gathered as u32) << (8 * j);
    }
    bits
}

/// The position of the `k`-th set bit of `bits` (`k` below their number):
/// a byte at a time, within the byte from a table, where clearing the
/// lowest bit `k` times was a loop whose end the processor could not
/// predict.
#[inline(always)]
fn nth_bit(bytes: [u8; 4], mut k: usize) -> u8 {
    for (j, byte) in bytes.into_iter().enumerate() {
        let here = usize::from(ONES[byte as usize]);
        if k < here {
            return 8 * j as u8 + NTH[byte as usize][k];
        }
        k -= here;
    }
    unreachable!("k below the number of set bits")
}

/// `ONES[b]`: the set bits of byte `b` (`count_ones` without the `popcnt`
/// instruction, which the x86-64 baseline lacks, is a dozen).
static ONES: [u8; 256] = {
    let mut table = [0; 256];
    let mut b = 0;
    while b < 256 {
        table[b] = (b as u8).count_ones() as u8;
        b += 1;
    }
    table
};

/// `NTH[b][k]`: the position of the `k`-th set bit of byte `b`.
static NTH: [[u8; 8]; 256] = {
    let mut table = [[0; 8]; 256];
    let mut b = 0;
    while b < 256 {
        let (mut k, mut bit) = (0, 0);
        while bit < 8 {
            if b >> bit & 1 != 0 {
                table[b][k] = bit as u8;
                k += 1;
            }
            bit += 1;
        }
        b += 1;
    }
    table
};

fn write_observations<S: Model>(s: &S, obs: &mut [u8], k: usize) {
    for (i, row) in obs.chunks_exact_mut(k).enumerate() {
        s.write_observation(i, row);
    }
}

fn write_all<S: Model>(s: &mut S, obs: &mut [u8], mask: &mut [u8], k: usize) {
    let rows = obs
        .chunks_exact_mut(k)
        .zip(mask.chunks_exact_mut(S::ACTIONS));
    for (i, (obs, mask)) in rows.enumerate() {
        s.write_row(i, obs, mask);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngExt;

    /// The legal actions' bits and the `k`-th of them, against one byte
    /// and one bit at a time.
    #[test]
    fn picks_the_kth_legal_action() {
        let mut rng = stream(8, 0);
        for _ in 0..20_000 {
            let len = if rng.random::<bool>() { 9 } else { 19 };
            let row: Vec<u8> = (0..len)
                .map(|_| match rng.random_range(0..4) {
                    0 => rng.random(),
                    1 => 1,
                    _ => 0,
                })
                .collect();
            let want = row
                .iter()
                .enumerate()
                .fold(0u32, |bits, (a, &v)| bits | ((v != 0) as u32) << a);
            assert_eq!(legal_bits(&row), want, "{row:?}");
            let ones: u32 = want
                .to_le_bytes()
                .iter()
                .map(|&b| u32::from(ONES[b as usize]))
                .sum();
            assert_eq!(ones, want.count_ones());
            for k in 0..want.count_ones() as usize {
                let mut rest = want;
                (0..k).for_each(|_| rest &= rest - 1);
                assert_eq!(
                    u32::from(nth_bit(want.to_le_bytes(), k)),
                    rest.trailing_zeros()
                );
            }
        }
    }
}
