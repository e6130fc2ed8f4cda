//! The live processes as `skillbus ps` shows them: an aligned table or one JSON object per
//! process.

use serde_json::json;

use crate::presence::{LiveProcess, now_ms};

/// The table of `processes` (role, instance, host, pid, uptime, version, what it serves), a
/// line each.
pub fn table(processes: &[LiveProcess]) -> String {
    let mut out = format!(
        "{:<10} {:<28} {:<20} {:>8} {:>10}  {:<8} SERVES\n",
        "ROLE", "INSTANCE", "HOST", "PID", "UPTIME", "VERSION"
    );
    for p in processes {
        out.push_str(
            match &p.info {
                Some(i) => format!(
                    "{:<10} {:<28} {:<20} {:>8} {:>10}  {:<8} {}",
                    p.role,
                    p.instance,
                    i.host,
                    i.pid,
                    uptime(now_ms().saturating_sub(i.started_ms)),
                    i.version,
                    if i.serves.is_empty() {
                        "-".to_owned()
                    } else {
                        i.serves.join(", ")
                    }
                ),
                None => format!(
                    "{:<10} {:<28} {:<20} {:>8} {:>10}  {:<8} -",
                    p.role, p.instance, "?", "?", "?", "-"
                ),
            }
            .trim_end(),
        );
        out.push('\n');
    }
    out
}

/// `p` as one JSON object (null fields when it did not describe itself).
pub fn json(p: &LiveProcess) -> serde_json::Value {
    let info = p.info.as_ref();
    json!({
        "role": p.role,
        "instance": p.instance,
        "host": info.map(|i| i.host.clone()),
        "pid": info.map(|i| i.pid),
        "uptime_s": info.map(|i| now_ms().saturating_sub(i.started_ms) / 1000),
        "version": info.map(|i| i.version.clone()),
        "serves": info.map(|i| i.serves.clone()),
    })
}

/// `42s`, `3m07s` or `2h05m`.
fn uptime(ms: u64) -> String {
    let s = ms / 1000;
    match s {
        0..60 => format!("{s}s"),
        60..3600 => format!("{}m{:02}s", s / 60, s % 60),
        _ => format!("{}h{:02}m", s / 3600, (s % 3600) / 60),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uptimes_are_short() {
        assert_eq!(uptime(42_000), "42s");
        assert_eq!(uptime(187_000), "3m07s");
        assert_eq!(uptime(7_500_000), "2h05m");
    }

    #[test]
    fn a_silent_process_has_question_marks() {
        let p = LiveProcess {
            role: "sim".into(),
            instance: "a".into(),
            info: None,
        };
        let t = table(std::slice::from_ref(&p));
        assert!(
            t.lines().nth(1).unwrap_or("").ends_with("?  -        -"),
            "{t}"
        );
        assert!(json(&p)["pid"].is_null());
    }
}
