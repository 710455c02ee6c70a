//! Discrete-event core: integer time and the future-event set (ARCHITECTURE.md §2).
//!
//! Owns simulated time and event ordering. It knows nothing about vehicles, packets or files:
//! events are a type parameter, so the same scheduler serves the simulation and the benches.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// Simulated time in integer nanoseconds. No float time is ever compared.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default, serde::Serialize)]
pub struct SimTime(pub u64);

/// A time written in seconds, as a configuration gives it: the resolved configuration (and
/// its hash) reads as the file's numbers do.
pub fn serialize_secs<S: serde::Serializer>(t: &SimTime, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_f64(t.as_secs_f64())
}

impl SimTime {
    pub const ZERO: SimTime = SimTime(0);
    pub const NANOS_PER_SEC: u64 = 1_000_000_000;

    /// Rounds to the nearest nanosecond; negative or non-finite inputs clamp to zero
    /// (validated configs never pass those).
    pub fn from_secs_f64(s: f64) -> SimTime {
        if s.is_finite() && s > 0.0 {
            SimTime(round_to_u64(s * Self::NANOS_PER_SEC as f64))
        } else {
            SimTime::ZERO
        }
    }

    pub fn as_secs_f64(self) -> f64 {
        self.0 as f64 / Self::NANOS_PER_SEC as f64
    }

    /// Two spans within one run in seconds, each equal to its `as_secs_f64`, at the cost of
    /// one. A run's times stay below 2⁶³ ns (durations are validated up to 10⁷ s), where
    /// i64 → f64 rounds as u64 → f64 does but is one instruction on x86-64's baseline, not a
    /// dozen; and the pair shares one vector division.
    #[inline]
    pub fn spans_secs(a: SimTime, b: SimTime) -> (f64, f64) {
        debug_assert!(a.0 <= i64::MAX as u64 && b.0 <= i64::MAX as u64);
        let (a, b) = (a.0 as i64 as f64, b.0 as i64 as f64);
        #[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
        {
            use std::arch::x86_64::{_mm_cvtsd_f64, _mm_div_pd, _mm_set_pd, _mm_set1_pd, _mm_unpackhi_pd};
            // SAFETY: the build enables SSE2 (x86-64's baseline), and these touch no memory.
            // IEEE division rounds each lane as the scalar division does.
            unsafe {
                let q = _mm_div_pd(_mm_set_pd(b, a), _mm_set1_pd(Self::NANOS_PER_SEC as f64));
                (_mm_cvtsd_f64(q), _mm_cvtsd_f64(_mm_unpackhi_pd(q, q)))
            }
        }
        #[cfg(not(all(target_arch = "x86_64", target_feature = "sse2")))]
        (a / Self::NANOS_PER_SEC as f64, b / Self::NANOS_PER_SEC as f64)
    }

    /// Whole microseconds, rounded half up (as `(secs · 10⁶).round()` is, without floats).
    pub fn as_micros_rounded(self) -> u64 {
        (self.0 + 500) / 1000
    }

    pub fn saturating_sub(self, other: SimTime) -> SimTime {
        SimTime(self.0.saturating_sub(other.0))
    }
}

impl std::ops::Add for SimTime {
    type Output = SimTime;
    fn add(self, rhs: SimTime) -> SimTime {
        SimTime(self.0.saturating_add(rhs.0))
    }
}

/// `x.round() as u64` (half away from zero, saturating) for `x ≥ 0`, inline: x86-64's
/// baseline instruction set has no rounding instruction, so `f64::round` is a library call,
/// and this one runs at every reception's delay. Exact: below 2⁵³ both the truncation and
/// `x − t` are exact; above it `x` is already an integer.
#[inline]
pub fn round_to_u64(x: f64) -> u64 {
    let t = x as u64;
    t.saturating_add((x - t as f64 >= 0.5) as u64)
}

/// `x.floor() as i64` (saturating), inline, for the same reason as [`round_to_u64`].
#[inline]
pub fn floor_to_i64(x: f64) -> i64 {
    let t = x as i64;
    t.saturating_sub((t as f64 > x) as i64)
}

/// Asks the processor to bring `*value` into cache, without waiting for it: for data the
/// run will touch a little later that is likely not in cache (the next event's agent, in
/// swarms larger than the cache). A hint only: it never faults and changes no result.
#[inline(always)]
pub fn prefetch<T: ?Sized>(value: &T) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        let p = (value as *const T).cast::<i8>();
        for line in 0..std::mem::size_of_val(value).div_ceil(64) {
            // SAFETY: a prefetch reads no memory in the language's sense and cannot fault;
            // every address is within a live value.
            unsafe { _mm_prefetch::<_MM_HINT_T0>(p.wrapping_add(64 * line)) };
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = value;
}

/// One pending event. Ordered by `(time, seq)` only, packed into one integer key (time in
/// the high 64 bits) so a heap comparison is a single 128-bit compare; the payload never
/// takes part.
struct Entry<E> {
    key: u128,
    event: E,
}

impl<E> Entry<E> {
    fn time(&self) -> SimTime {
        SimTime((self.key >> 64) as u64)
    }
}

impl<E> PartialEq for Entry<E> {
    fn eq(&self, other: &Self) -> bool {
        self.key == other.key
    }
}
impl<E> Eq for Entry<E> {}
impl<E> PartialOrd for Entry<E> {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl<E> Ord for Entry<E> {
    // Reversed so that `BinaryHeap` (a max-heap) pops the earliest `(time, seq)` first.
    fn cmp(&self, other: &Self) -> Ordering {
        other.key.cmp(&self.key)
    }
}

/// Future-event set: a binary heap keyed by `(time, seq)`. `seq` is a global insertion
/// counter, so events scheduled for the same instant run in scheduling order (FIFO).
pub struct Scheduler<E> {
    heap: BinaryHeap<Entry<E>>,
    seq: u64,
    now: SimTime,
    /// Key of the event popped last.
    key: u128,
    processed: u64,
}

impl<E> Default for Scheduler<E> {
    fn default() -> Self {
        Self::with_capacity(0)
    }
}

impl<E> Scheduler<E> {
    pub fn with_capacity(capacity: usize) -> Self {
        Scheduler {
            heap: BinaryHeap::with_capacity(capacity),
            seq: 0,
            now: SimTime::ZERO,
            key: 0,
            processed: 0,
        }
    }

    /// Current simulated time: the time of the last event popped.
    pub fn now(&self) -> SimTime {
        self.now
    }

    /// Number of events popped so far.
    pub fn processed(&self) -> u64 {
        self.processed
    }

    pub fn pending(&self) -> usize {
        self.heap.len()
    }

    /// Schedules `event` at `time`. A time in the past is moved to `now`, so time never
    /// decreases (handlers only schedule forward; this keeps the invariant unconditional).
    pub fn schedule(&mut self, time: SimTime, event: E) {
        let key = self.reserve(time);
        self.heap.push(Entry { key, event });
    }

    /// The `(time, seq)` key `schedule(time, ..)` would give, for an event the caller keeps
    /// in a queue of its own: it runs before this queue's events of greater key once the
    /// caller runs it on seeing them (see [`Scheduler::last_key`]) and counts it with
    /// [`Scheduler::count_processed`].
    pub fn reserve(&mut self, time: SimTime) -> u128 {
        let key = ((time.max(self.now).0 as u128) << 64) | self.seq as u128;
        self.seq += 1;
        key
    }

    /// The key of the event popped last.
    pub fn last_key(&self) -> u128 {
        self.key
    }

    /// Counts an event run from the caller's own queue.
    pub fn count_processed(&mut self) {
        self.processed += 1;
    }

    /// Schedules `event` `delay` after now.
    pub fn schedule_in(&mut self, delay: SimTime, event: E) {
        self.schedule(self.now + delay, event);
    }

    /// The earliest event, left in place.
    pub fn peek(&self) -> Option<&E> {
        self.heap.peek().map(|e| &e.event)
    }

    /// Pops the earliest event and advances the clock to it.
    pub fn pop(&mut self) -> Option<(SimTime, E)> {
        let entry = self.heap.pop()?;
        self.now = entry.time();
        self.key = entry.key;
        self.processed += 1;
        Some((self.now, entry.event))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn simtime_round_trips_seconds() {
        assert_eq!(SimTime::from_secs_f64(1.5), SimTime(1_500_000_000));
        assert_eq!(SimTime::from_secs_f64(-3.0), SimTime::ZERO);
        assert_eq!(SimTime(250_000_000).as_secs_f64(), 0.25);
    }

    proptest! {
        // Invariants of ARCHITECTURE.md §2: time never decreases and equal times pop in FIFO order.
        #[test]
        fn pops_in_time_then_fifo_order(times in proptest::collection::vec(0u64..20, 1..200)) {
            let mut s = Scheduler::default();
            for (i, t) in times.iter().enumerate() {
                s.schedule(SimTime(*t), i);
            }
            let mut last: Option<(SimTime, usize)> = None;
            while let Some((t, i)) = s.pop() {
                prop_assert_eq!(t, SimTime(times[i]));
                if let Some((lt, li)) = last {
                    prop_assert!(t >= lt);
                    if t == lt {
                        prop_assert!(i > li, "same-time events must keep scheduling order");
                    }
                }
                last = Some((t, i));
            }
            prop_assert_eq!(s.processed(), times.len() as u64);
        }
    }

    #[test]
    fn inline_rounding_is_the_library_rounding() {
        let edges = [
            0.0,
            0.49999999999999994,
            0.5,
            1.5,
            2.5,
            4503599627370495.5,
            9007199254740993.0,
            1.8446744073709552e19,
            1e30,
            f64::INFINITY,
        ];
        for x in edges {
            assert_eq!(round_to_u64(x), x.round() as u64, "{x}");
        }
        for x in edges
            .iter()
            .flat_map(|&x| [x, -x, x + 0.25, -x - 0.75])
            .chain([f64::NAN, -1e300])
        {
            assert_eq!(floor_to_i64(x), x.floor() as i64, "{x}");
        }
    }

    proptest! {
        #[test]
        fn inline_rounding_matches_on_any_float(bits in any::<u64>()) {
            let x = f64::from_bits(bits);
            if x >= 0.0 {
                prop_assert_eq!(round_to_u64(x), x.round() as u64);
            }
            prop_assert_eq!(floor_to_i64(x), x.floor() as i64);
            let y = (bits >> 11) as f64 / 1024.0; // seconds-sized values with fractions
            prop_assert_eq!(round_to_u64(y), y.round() as u64);
            prop_assert_eq!(floor_to_i64(-y), (-y).floor() as i64);
        }

        #[test]
        fn paired_spans_are_each_as_secs(a in 0..=i64::MAX as u64, b in 0..=i64::MAX as u64) {
            let (sa, sb) = SimTime::spans_secs(SimTime(a), SimTime(b));
            prop_assert_eq!(sa.to_bits(), SimTime(a).as_secs_f64().to_bits());
            prop_assert_eq!(sb.to_bits(), SimTime(b).as_secs_f64().to_bits());
        }
    }

    #[test]
    fn paired_spans_at_the_edges() {
        let edges = [
            0,
            1,
            999_999_999,
            1_000_000_000,
            (1 << 53) + 1,
            10u64.pow(16),
            i64::MAX as u64,
        ];
        for a in edges {
            for b in edges {
                let want = (SimTime(a).as_secs_f64(), SimTime(b).as_secs_f64());
                assert_eq!(SimTime::spans_secs(SimTime(a), SimTime(b)), want, "{a} {b}");
            }
        }
    }

    #[test]
    fn past_events_run_now_not_before() {
        let mut s = Scheduler::default();
        s.schedule(SimTime(10), 'a');
        assert_eq!(s.pop(), Some((SimTime(10), 'a')));
        s.schedule(SimTime(5), 'b');
        assert_eq!(s.pop(), Some((SimTime(10), 'b')));
    }

    #[test]
    fn a_reserved_key_orders_with_scheduled_events() {
        let mut s = Scheduler::default();
        s.schedule(SimTime(10), 'a');
        let kept = s.reserve(SimTime(10)); // after 'a', before 'b' at the same time
        s.schedule(SimTime(10), 'b');
        assert_eq!(s.pop(), Some((SimTime(10), 'a')));
        assert!(kept > s.last_key());
        assert_eq!(s.pop(), Some((SimTime(10), 'b')));
        assert!(kept < s.last_key());
        s.count_processed();
        assert_eq!(s.processed(), 3);
    }
}
