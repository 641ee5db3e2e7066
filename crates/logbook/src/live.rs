//! `--live`: the log's topics served on a Foxglove WebSocket while the run goes.
//!
//! The server is one more sink on the log's foxglove context, so it gets exactly the messages
//! the file gets, with the same simulated timestamps. Messages logged once (the URDF, the
//! parameters) are sent again to each client that subscribes to them later, to that client only:
//! the file never sees them twice. Pacing (real time) sleeps in the tick loop; nothing of the wall
//! clock enters the file.

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use foxglove::websocket::{ChannelView, Client, ServerListener};
use foxglove::{ChannelId, PartialMetadata, SinkId, WebSocketServerHandle};

/// Subscriptions to the once-only topics not yet answered: (channel, client sink).
#[derive(Default)]
struct Pending(Mutex<Vec<(ChannelId, SinkId)>>);

impl ServerListener for Pending {
    fn on_subscribe(&self, client: Client, channel: ChannelView) {
        if let Some(sink) = client.sink_id() {
            self.0
                .lock()
                .expect("no panics while held")
                .push((channel.id(), sink));
        }
    }
}

/// A running live view.
pub struct Live {
    server: Option<WebSocketServerHandle>,
    pending: Arc<Pending>,
    once: Vec<crate::setup::OnceMessage>,
    realtime: bool,
    start: Option<Instant>,
    pub port: u16,
}

impl Live {
    pub(crate) fn start(
        context: &Arc<foxglove::Context>,
        host: &str,
        port: u16,
        realtime: bool,
        once: Vec<crate::setup::OnceMessage>,
    ) -> Result<Self, foxglove::FoxgloveError> {
        let pending = Arc::new(Pending::default());
        let server = context
            .websocket_server()
            .name("run-scenario")
            .bind(host, port)
            .listener(pending.clone())
            .start_blocking()?;
        let port = server.port();
        Ok(Self {
            server: Some(server),
            pending,
            once,
            realtime,
            start: None,
            port,
        })
    }

    /// Answers late subscriptions, then waits until wall time catches up with `time` (s) when
    /// paced to real time.
    pub(crate) fn after_tick(&mut self, time: f64) {
        let pending: Vec<_> = std::mem::take(&mut *self.pending.0.lock().expect("no panics"));
        for (id, sink) in pending {
            for (ch, msg) in &self.once {
                if ch.id() == id {
                    ch.log_with_meta_to_sink(msg, PartialMetadata::with_log_time(0u64), Some(sink));
                }
            }
        }
        if self.realtime {
            let start = *self.start.get_or_insert_with(Instant::now);
            let due = start + Duration::from_secs_f64(time.max(0.0));
            let now = Instant::now();
            if due > now {
                std::thread::sleep(due - now);
            }
        }
    }
}

impl Drop for Live {
    fn drop(&mut self) {
        if let Some(s) = self.server.take() {
            s.stop().wait_blocking();
        }
    }
}
