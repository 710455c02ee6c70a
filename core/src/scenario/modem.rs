//! Modems as data: `channel.modem = "NAME"` names one of the files in
//! `channel-models/modems/` (compiled in, so a run needs no checkout), or `"PATH.toml"` a file
//! of the user's, relative to the file that names it. The modem's keys become the lowest-
//! priority source of `[channel]`: the channel file and the scenario override any of them,
//! and a key of the reference the modem file sets that this channel does not read (a
//! modem's `frequency_khz` on a channel without `loss = "snr"`) is ignored: it describes the
//! device. A key the reference does not have is refused at its line.

use super::source::{Config, ConfigError, ErrorKind, SourceFile};

/// Every bundled modem file, by name (a test checks this against the folder).
pub const BUNDLED: &[(&str, &str)] = &[
    (
        "fsk-1000",
        include_str!("../../../channel-models/modems/fsk-1000.toml"),
    ),
    (
        "janus-80",
        include_str!("../../../channel-models/modems/janus-80.toml"),
    ),
    (
        "ns3-default",
        include_str!("../../../channel-models/modems/ns3-default.toml"),
    ),
    (
        "redline-80",
        include_str!("../../../channel-models/modems/redline-80.toml"),
    ),
    (
        "uwave-78",
        include_str!("../../../channel-models/modems/uwave-78.toml"),
    ),
    (
        "whoi-fsk-80",
        include_str!("../../../channel-models/modems/whoi-fsk-80.toml"),
    ),
    (
        "whoi-psk-5400",
        include_str!("../../../channel-models/modems/whoi-psk-5400.toml"),
    ),
];

/// Includes the modem `channel.modem` names, if any, below every other source of `[channel]`.
pub(super) fn include(cfg: &mut Config) -> Result<(), ConfigError> {
    const KEY: &str = "channel.modem";
    if !cfg.has(KEY) {
        return Ok(());
    }
    let name = cfg.string(KEY, None)?;
    let file = if name.ends_with(".toml") {
        SourceFile::load(&cfg.folder_of(KEY).join(&name))?
    } else {
        let names: Vec<&str> = BUNDLED.iter().map(|(n, _)| *n).collect();
        // Validates the name (a "not allowed" error lists the bundled ones).
        cfg.one_of(KEY, None, &names)?;
        let text = BUNDLED.iter().find(|(n, _)| *n == name).expect("validated").1;
        let shown = format!("channel-models/modems/{name}.toml");
        SourceFile::parse(std::path::Path::new(&shown), text.to_string())?
    };
    // A modem file describes one device: it names no other (the line would be ignored).
    if let Some(at) = file.position_of("modem") {
        let reason = "a modem file describes one device and cannot name another modem: copy the other's keys here, or name it in the channel".to_string();
        return Err(file.error(at, ErrorKind::conflict("modem", KEY, reason)));
    }
    cfg.include_device("channel", file);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_file_in_the_folder_is_bundled() {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../channel-models/modems");
        let mut files: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|f| f.ends_with(".toml"))
            .collect();
        files.sort();
        let bundled: Vec<String> = BUNDLED.iter().map(|(n, _)| format!("{n}.toml")).collect();
        assert_eq!(files, bundled);
        for (name, text) in BUNDLED {
            let on_disk = std::fs::read_to_string(format!("{dir}/{name}.toml")).unwrap();
            assert_eq!(&on_disk, text, "{name}");
        }
    }

    #[test]
    fn every_bundled_modem_says_where_its_figures_come_from() {
        for (name, text) in BUNDLED {
            let comment: Vec<&str> = text.lines().take_while(|l| l.starts_with('#')).collect();
            assert!(comment.len() >= 3, "{name}: a modem file opens with its source");
            assert!(
                comment.iter().any(|l| l.starts_with("# Source: ")),
                "{name}: a `# Source:` line"
            );
            for key in [
                "bitrate_bps",
                "frequency_khz",
                "bandwidth_khz",
                "tx_power_w",
                "rx_power_w",
                "idle_power_w",
                "sleep_power_w",
            ] {
                assert!(
                    text.lines().any(|l| l.starts_with(&format!("{key} ="))),
                    "{name}: {key}"
                );
            }
        }
    }
}
