//! The `[channel]` table: propagation, the ocean, loss and fading, the receiver, the MAC
//! and the modem's power.

pub use source::{Config, ConfigError, ErrorKind, Range};

use super::{ocean, source};
use crate::acoustic::{Channel, Erasure, Fading, Loss, Mac, Modulation, Power, RxModel, Snr, SoundSpeed};

/// `channel.propagation`: Thorp's straight-line model, rays through the ocean, or no loss.
#[derive(Debug, Clone, Copy, PartialEq, Eq, strum::EnumString, strum::IntoStaticStr, strum::VariantNames)]
#[strum(serialize_all = "kebab-case")]
enum Propagation {
    Thorp,
    Rays,
    Ideal,
}

/// `channel.loss`: the loss model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, strum::EnumString, strum::IntoStaticStr, strum::VariantNames)]
#[strum(serialize_all = "kebab-case")]
enum LossKind {
    None,
    Bernoulli,
    GilbertElliott,
    Snr,
}

/// `channel.receiver`: how a power model's SNR becomes a reception.
#[derive(Debug, Clone, Copy, PartialEq, Eq, strum::EnumString, strum::IntoStaticStr, strum::VariantNames)]
#[strum(serialize_all = "kebab-case")]
enum Receiver {
    Threshold,
    Ber,
    Umodem,
}

/// `channel.fading`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, strum::EnumString, strum::IntoStaticStr, strum::VariantNames)]
#[strum(serialize_all = "kebab-case")]
enum FadingKind {
    None,
    Rayleigh,
    Rician,
}

/// `channel.mac`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, strum::EnumString, strum::IntoStaticStr, strum::VariantNames)]
#[strum(serialize_all = "kebab-case")]
enum MacKind {
    None,
    Aloha,
    Tdma,
    Cw,
}

/// `channel.sound_speed`: a constant or Mackenzie's formula.
#[derive(Debug, Clone, Copy, PartialEq, Eq, strum::EnumString, strum::IntoStaticStr, strum::VariantNames)]
#[strum(serialize_all = "kebab-case")]
enum SoundKind {
    Constant,
    Mackenzie,
}

pub(super) fn read_channel(
    cfg: &mut Config,
    agents: usize,
) -> Result<(String, Channel, Option<crate::acoustic::ocean::Ocean>), ConfigError> {
    let name = cfg.string("channel.name", Some("inline"))?;
    // Rays through an ocean (acoustic::ocean) give each link its loss and first-arrival
    // delay; they need a power model to turn loss into reception.
    let propagation = cfg.choice("channel.propagation", Some(Propagation::Thorp))?;
    let ocean = if propagation == Propagation::Rays {
        if cfg.choice("channel.loss", Some(LossKind::None))? != LossKind::Snr {
            let reason = "`propagation = \"rays\"` needs the power model `loss = \"snr\"` (the rays give the transmission loss)";
            let kind = ErrorKind::conflict("channel.propagation", "channel.loss", reason);
            return Err(cfg.error("channel.propagation", kind));
        }
        Some(ocean::read(cfg, "channel.ocean")?)
    } else {
        // A channel file's ocean under `propagation = "thorp"` (the straight-line model on
        // the same channel, for comparison) is still checked, and not used.
        if cfg.has("channel.ocean.depth_m") {
            ocean::read(cfg, "channel.ocean")?;
        }
        None
    };
    let range_m = if cfg.has("channel.range_m") {
        Some(cfg.f64("channel.range_m", None, Range::positive(1e7))?)
    } else {
        None
    };
    // Read whatever the receiver: a modem file states its modulation for every channel.
    let modulation = cfg.choice("channel.modulation", Some(Modulation::Bfsk))?;
    let prob = Range::closed(0.0, 1.0);
    let loss = match cfg.choice("channel.loss", Some(LossKind::None))? {
        LossKind::None => Loss::Erasure(Erasure::None),
        LossKind::Bernoulli => Loss::Erasure(Erasure::Bernoulli {
            p: cfg.f64("channel.p", None, prob)?,
        }),
        LossKind::GilbertElliott => Loss::Erasure(Erasure::GilbertElliott {
            p_gb: cfg.f64("channel.p_gb", None, Range::closed(1e-9, 1.0))?,
            p_bg: cfg.f64("channel.p_bg", None, Range::closed(1e-9, 1.0))?,
            loss_good: cfg.f64("channel.loss_good", Some(0.0), prob)?,
            loss_bad: cfg.f64("channel.loss_bad", Some(1.0), prob)?,
        }),
        LossKind::Snr => {
            let receiver_kind = cfg.choice("channel.receiver", Some(Receiver::Threshold))?;
            // Every receiver's thresholds may sit beside the choice (read, used when chosen), so
            // that `--set channel.receiver=...` switches receivers without another edit.
            let acquisition_db =
                cfg.f64("channel.acquisition_db", Some(10.0), Range::closed(-50.0, 100.0))?;
            let decoding_db = cfg.f64("channel.decoding_db", Some(8.0), Range::closed(-50.0, 100.0))?;
            let receiver = match receiver_kind {
                Receiver::Ber => RxModel::Ber { modulation },
                Receiver::Umodem => RxModel::Umodem { acquisition_db },
                Receiver::Threshold => RxModel::Threshold {
                    acquisition_db,
                    decoding_db,
                },
            };
            Loss::Snr(Snr {
                source_level_db: cfg.f64("channel.source_level_db", None, Range::closed(100.0, 250.0))?,
                frequency_khz: cfg.f64("channel.frequency_khz", None, Range::closed(0.4, 1000.0))?,
                bandwidth_khz: cfg.f64("channel.bandwidth_khz", None, Range::positive(1000.0))?,
                spreading_k: cfg.f64("channel.spreading_k", Some(1.5), Range::closed(1.0, 2.0))?,
                lossless: propagation == Propagation::Ideal,
                wind_mps: cfg.f64("channel.wind_mps", Some(0.0), Range::closed(0.0, 50.0))?,
                shipping: cfg.f64("channel.shipping", Some(0.0), prob)?,
                receiver,
                capture: cfg.bool("channel.capture", true)?,
                cull_snr_db: cfg.f64("channel.cull_snr_db", Some(-10.0), Range::closed(-100.0, 0.0))?,
                fading: match cfg.choice("channel.fading", Some(FadingKind::None))? {
                    FadingKind::None => Fading::None,
                    FadingKind::Rayleigh => Fading::Rayleigh,
                    FadingKind::Rician => Fading::Rician {
                        k: cfg.f64("channel.rician_k", None, Range::closed(0.0, 1000.0))?,
                    },
                },
            })
        }
    };
    let chosen = cfg.choice("channel.mac", Some(MacKind::Aloha))?;
    // Every MAC's parameters may sit beside the choice (checked, and used only when chosen),
    // so that `--set channel.mac=...` switches MACs without another edit.
    let tdma = if chosen == MacKind::Tdma || cfg.has("channel.tdma_slot_s") {
        Some(Mac::Tdma {
            slot_s: cfg.f64("channel.tdma_slot_s", None, Range::duration(3600.0))?,
            slots: cfg.count("channel.tdma_slots", Some(agents as u64), 1, 1 << 20)? as u32,
        })
    } else {
        None
    };
    // ns-3's UanMacCw defaults: CW 10, SlotTime 20 ms.
    let cw = Mac::Cw {
        cw: cfg.count("channel.cw_slots", Some(10), 1, 1 << 20)? as u32,
        slot_s: cfg.f64("channel.cw_slot_s", Some(0.02), Range::duration(3600.0))?,
    };
    let mac = match chosen {
        MacKind::None => Mac::None,
        MacKind::Aloha => Mac::Aloha,
        MacKind::Tdma => tdma.expect("read above"),
        MacKind::Cw => cw,
    };
    let sound = match cfg.choice("channel.sound_speed", Some(SoundKind::Constant))? {
        SoundKind::Mackenzie => SoundSpeed::Mackenzie {
            temperature_c: cfg.f64("channel.temperature_c", None, Range::closed(-2.0, 40.0))?,
            salinity_psu: cfg.f64("channel.salinity_psu", Some(35.0), Range::closed(0.0, 45.0))?,
        },
        SoundKind::Constant => SoundSpeed::Constant {
            c_mps: cfg.f64(
                "channel.sound_speed_mps",
                Some(1500.0),
                Range::closed(1300.0, 1700.0),
            )?,
        },
    };
    let channel = Channel {
        range_m,
        loss,
        mac,
        half_duplex: cfg.bool("channel.half_duplex", !matches!(mac, Mac::None))?,
        sound,
        bitrate_bps: cfg.f64("channel.bitrate_bps", Some(1000.0), Range::positive(1e9))?,
        preamble_s: cfg.f64("channel.preamble_s", Some(0.0), Range::closed(0.0, 60.0))?,
        // ns-3's UAN MACs put a 3-byte UanHeaderCommon (source, destination, type) on every
        // packet; without a MAC there is no framing.
        mac_header_bits: cfg.u64(
            "channel.mac_header_bits",
            Some(if matches!(mac, Mac::None) { 0 } else { 24 }),
            1 << 16,
        )? as u32,
        culling: cfg.bool("channel.culling", true)?,
        power: read_power(cfg)?,
        battery_j: if cfg.has("channel.battery_j") {
            Some(cfg.f64("channel.battery_j", None, Range::closed(0.0, 1e12))?)
        } else {
            None
        },
    };
    Ok((name, channel, ocean))
}

/// The modem's power by state (`channel.*_power_w`; defaults: ns-3's acoustic modem energy
/// model, [`Power::NS3`]).
pub(super) fn read_power(cfg: &mut Config) -> Result<Power, ConfigError> {
    let watts = Range::closed(0.0, 1e5);
    let d = Power::NS3;
    Ok(Power {
        tx_w: cfg.f64("channel.tx_power_w", Some(d.tx_w), watts)?,
        rx_w: cfg.f64("channel.rx_power_w", Some(d.rx_w), watts)?,
        idle_w: cfg.f64("channel.idle_power_w", Some(d.idle_w), watts)?,
        sleep_w: cfg.f64("channel.sleep_power_w", Some(d.sleep_w), watts)?,
    })
}
