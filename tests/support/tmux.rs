//! A tmux server of the test's own for end-to-end tests of the real binary: start a
//! detached session, send keys, type text, read the screen, wait for text (bounded).

use std::process::{Command, Output};
use std::time::{Duration, Instant};

/// A tmux server of our own, killed when dropped.
pub struct Tmux {
    socket: String,
    pub session: String,
}

impl Tmux {
    /// A detached `width` x `height` session running `command` in `dir` (tmux must be on
    /// PATH).
    pub fn start(tag: &str, dir: &std::path::Path, width: u16, height: u16, command: &str) -> Tmux {
        let version = Command::new("tmux").arg("-V").output();
        assert!(
            version.is_ok_and(|o| o.status.success()),
            "this test needs tmux on PATH (apt-get install tmux; .ci/run installs it)"
        );
        let id = format!("cablescope-{tag}-{}", std::process::id());
        let tmux = Tmux {
            socket: id.clone(),
            session: id,
        };
        let (w, h) = (width.to_string(), height.to_string());
        let out = tmux.run(&[
            "new-session",
            "-d",
            "-s",
            &tmux.session,
            "-x",
            &w,
            "-y",
            &h,
            "-c",
            dir.to_str().unwrap(),
            command,
        ]);
        assert!(out.status.success(), "tmux new-session: {out:?}");
        tmux
    }

    pub fn run(&self, args: &[&str]) -> Output {
        // The server a new session starts keeps what it inherits: under the spawn lock.
        super::cli::output(Command::new("tmux").arg("-L").arg(&self.socket).args(args))
    }

    pub fn keys(&self, keys: &[&str]) {
        let mut args = vec!["send-keys", "-t", &self.session];
        args.extend(keys);
        let out = self.run(&args);
        assert!(out.status.success(), "send-keys {keys:?}: {out:?}");
    }

    /// Types `text` literally (it may start with '-').
    pub fn type_text(&self, text: &str) {
        self.keys(&["-l", "--", text]);
    }

    pub fn screen(&self) -> String {
        String::from_utf8_lossy(
            &self
                .run(&["capture-pane", "-p", "-t", &self.session])
                .stdout,
        )
        .into_owned()
    }

    /// Polls the screen until it contains `text`; fails with the last screen after `timeout`.
    pub fn wait_for(&self, text: &str, timeout: Duration) -> String {
        self.wait_until(&format!("'{text}' on screen"), timeout, |screen| {
            screen.contains(text)
        })
    }

    /// Polls the screen until `done` holds for it; fails naming `what` with the last screen
    /// after `timeout`.
    pub fn wait_until(
        &self,
        what: &str,
        timeout: Duration,
        mut done: impl FnMut(&str) -> bool,
    ) -> String {
        let start = Instant::now();
        loop {
            let screen = self.screen();
            if done(&screen) {
                return screen;
            }
            assert!(
                start.elapsed() < timeout,
                "no {what} after {timeout:?}:\n{screen}"
            );
            std::thread::sleep(Duration::from_millis(100));
        }
    }

    pub fn alive(&self) -> bool {
        self.run(&["has-session", "-t", &self.session])
            .status
            .success()
    }
}

impl Drop for Tmux {
    fn drop(&mut self) {
        let _ = self.run(&["kill-server"]);
    }
}
