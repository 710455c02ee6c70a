//! A modem's energy: power × time in each state, as ns-3's AcousticModemEnergyModel counts
//! it (transmitting, receiving a packet it is locked on, idle, asleep), and a battery that
//! stops the modem at the instant it runs out.
//!
//! Pure state, integrated in time order by the caller (the receiver's timeline).

use serde::Serialize;

use crate::engine::SimTime;

/// Power drawn in each state, W (`channel.tx_power_w`, `rx_power_w`, `idle_power_w`,
/// `sleep_power_w`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Power {
    pub tx_w: f64,
    pub rx_w: f64,
    pub idle_w: f64,
    pub sleep_w: f64,
}

impl Power {
    /// ns-3's AcousticModemEnergyModel defaults (the WHOI Micro-Modem): TxPowerW 50,
    /// RxPowerW 0.158, IdlePowerW 0.158, SleepPowerW 0.0058.
    pub const NS3: Power = Power {
        tx_w: 50.0,
        rx_w: 0.158,
        idle_w: 0.158,
        sleep_w: 0.0058,
    };

    fn watts(&self, s: State) -> f64 {
        match s {
            State::Tx => self.tx_w,
            State::Rx => self.rx_w,
            State::Idle => self.idle_w,
            State::Sleep => self.sleep_w,
        }
    }
}

/// A modem's state; with several at once the first applies (a modem sending while locked
/// on a packet, full-duplex, draws transmit power).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum State {
    Tx = 0,
    Rx = 1,
    Idle = 2,
    Sleep = 3,
}

/// One modem's time in each state and its battery.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Meter {
    power: Power,
    battery_j: Option<f64>,
    /// Integrated up to here.
    since: SimTime,
    /// Time in each state, indexed by [`State`].
    time: [SimTime; 4],
    depleted: Option<SimTime>,
}

impl Default for Meter {
    /// ns-3's defaults, no battery.
    fn default() -> Meter {
        Meter::new(Power::NS3, None)
    }
}

impl Meter {
    pub fn new(power: Power, battery_j: Option<f64>) -> Meter {
        Meter {
            power,
            battery_j,
            since: SimTime::ZERO,
            time: [SimTime::ZERO; 4],
            // An empty battery is empty from the start.
            depleted: (battery_j == Some(0.0)).then_some(SimTime::ZERO),
        }
    }

    /// Energy used so far, J: Σ power × time in each state.
    pub fn energy_j(&self) -> f64 {
        let [tx, rx, idle, sleep] = self.time.map(SimTime::as_secs_f64);
        let p = &self.power;
        p.tx_w * tx + p.rx_w * rx + p.idle_w * idle + p.sleep_w * sleep
    }

    /// Time spent in `state` so far.
    pub fn time(&self, state: State) -> SimTime {
        self.time[state as usize]
    }

    /// When the battery ran out, if it did (the modem has been off since).
    pub fn depleted(&self) -> Option<SimTime> {
        self.depleted
    }

    /// The time integrated up to.
    pub fn since(&self) -> SimTime {
        self.since
    }

    /// When the battery would run out if the modem stayed in `state` from now (`since`) to
    /// `until`: `until` itself if it lasts.
    pub fn lasts_until(&self, state: State, until: SimTime) -> SimTime {
        let mut probe = *self;
        probe.advance(until, state);
        probe.depleted.unwrap_or(until)
    }

    /// Counts [since, t) in `state`. With a battery the modem stops at the first nanosecond
    /// by which it has used all of it, and counts nothing after.
    pub fn advance(&mut self, t: SimTime, state: State) {
        if self.depleted.is_some() || t <= self.since {
            return;
        }
        let mut end = t;
        if let Some(b) = self.battery_j {
            let w = self.power.watts(state);
            let used = self.energy_j();
            let dt = t.0 - self.since.0;
            if w > 0.0 && used + w * dt as f64 * 1e-9 >= b {
                // The first whole nanosecond at which the battery is spent.
                let ns = (((b - used).max(0.0) / w) * 1e9).ceil() as u64;
                end = SimTime(self.since.0 + ns.min(dt));
                self.depleted = Some(end);
            }
        }
        self.time[state as usize].0 += end.0 - self.since.0;
        self.since = end;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(x: f64) -> SimTime {
        SimTime::from_secs_f64(x)
    }

    #[test]
    fn energy_is_power_times_time_in_each_state() {
        // ns-3's energy model test (uan-energy-model-test.cc): a node sends three 2 s
        // packets in 25 s at the defaults: 50 W × 6 s + 0.158 W × 19 s = 303.002 J.
        let mut m = Meter::new(Power::NS3, None);
        for k in 0..3 {
            let t0 = 10.0 * k as f64;
            m.advance(s(t0), State::Idle);
            m.advance(s(t0 + 2.0), State::Tx);
        }
        m.advance(s(25.0), State::Idle);
        assert_eq!(m.time(State::Tx), s(6.0));
        assert_eq!(m.time(State::Idle), s(19.0));
        assert!((m.energy_j() - 303.002).abs() < 1e-9, "{}", m.energy_j());
        assert_eq!(m.depleted(), None);
    }

    #[test]
    fn a_battery_stops_the_modem_at_the_instant_it_is_spent() {
        // 100 J: 2 s transmitting at 50 W uses it exactly, so the modem stops at 2 s and
        // counts nothing after.
        let mut m = Meter::new(Power::NS3, Some(100.0));
        m.advance(s(2.0), State::Tx);
        assert_eq!(m.depleted(), Some(s(2.0)));
        m.advance(s(10.0), State::Idle);
        assert_eq!(m.time(State::Idle), SimTime::ZERO);
        // Idle: 1 J lasts 1 / 0.158 s = 6.329113924 s.
        let mut m = Meter::new(Power::NS3, Some(1.0));
        m.advance(s(100.0), State::Idle);
        let at = m.depleted().unwrap();
        assert_eq!(at.0, (1e9 / 0.158f64).ceil() as u64);
        assert!((m.energy_j() - 1.0).abs() < 1e-9);
        // An empty battery is spent from the start.
        assert_eq!(Meter::new(Power::NS3, Some(0.0)).depleted(), Some(SimTime::ZERO));
    }
}
