//! A recorder whose sink is written by a thread of its own.

use super::{FlushPolicy, LogError, Recorder, RunSink};
use crate::control::Event;
use crate::experiment::Tick;
use rtrb::{Consumer, Producer, RingBuffer};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::Duration;

/// What the loop hands the writer: a tick's events come before the tick. The tick is held
/// inline, not boxed: a box would be an allocation per tick in the control loop.
#[derive(Clone, Copy)]
#[allow(clippy::large_enum_variant)]
enum Msg {
    Event(Event),
    Tick(Tick),
}

/// Default room in the queue, in messages (ticks and events): 2 s of ticks at 1 kHz, some
/// 3.4 MB.
pub const DEFAULT_QUEUE: usize = 2048;

/// How long the writer sleeps when the queue is empty before it looks again.
const IDLE_SLEEP: Duration = Duration::from_micros(200);

/// A [`Recorder`] on a thread of its own: [`record`](Self::record) copies the tick and its
/// events into a fixed, wait-free single-producer ring and returns; the writer thread formats
/// them, hands them to the sink and flushes as the [`FlushPolicy`] says, exactly as a
/// [`Recorder`] called in the loop would (the same files, byte for byte, flushed after the same
/// ticks). The control loop then does no formatting, no I/O, no system call, takes no lock
/// and allocates nothing per tick; the writer runs on another core.
///
/// When the queue is full (the writer has fallen [`DEFAULT_QUEUE`] messages behind: a
/// simulation running faster than the files can be written, or a stalled disk) `record`
/// waits for room, yielding its core: nothing is dropped. [`waits`](Self::waits) counts those
/// calls; in a loop paced by a real arm they are missed deadlines, and a non-zero count says
/// the queue or the disk is too small for the run.
///
/// A writer that fails (a full disk) stops; the next `record` (or [`finish`](Self::finish))
/// returns its error. Dropping the recorder without `finish` still lets the writer write
/// everything queued and close the files (the drop waits for it).
pub struct BackgroundRecorder<S: RunSink + Send + 'static> {
    queue: Option<Producer<Msg>>,
    writer: Option<JoinHandle<Result<S, LogError>>>,
    flushed: Arc<AtomicU64>,
    ticks: u64,
    waits: u64,
}

impl<S: RunSink + Send + 'static> std::fmt::Debug for BackgroundRecorder<S> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BackgroundRecorder")
            .field("ticks", &self.ticks)
            .field("flushed_ticks", &self.flushed_ticks())
            .field("waits", &self.waits)
            .finish_non_exhaustive()
    }
}

impl<S: RunSink + Send + 'static> BackgroundRecorder<S> {
    /// A recorder writing into `sink` from a new thread, with room for [`DEFAULT_QUEUE`]
    /// messages.
    pub fn new(sink: S, policy: FlushPolicy) -> Result<Self, LogError> {
        Self::with_queue(sink, policy, DEFAULT_QUEUE)
    }

    /// As [`new`](Self::new), with room for `capacity` messages (at least 2).
    pub fn with_queue(sink: S, policy: FlushPolicy, capacity: usize) -> Result<Self, LogError> {
        let (tx, rx) = RingBuffer::new(capacity.max(2));
        let flushed = Arc::new(AtomicU64::new(0));
        let shared = Arc::clone(&flushed);
        let writer = std::thread::Builder::new()
            .name("armctl-log".into())
            .spawn(move || write_loop(Recorder::new(sink, policy), rx, &shared))
            .map_err(|e| LogError::Writer {
                reason: format!("could not start the writer thread: {e}"),
            })?;
        Ok(Self {
            queue: Some(tx),
            writer: Some(writer),
            flushed,
            ticks: 0,
            waits: 0,
        })
    }

    /// Queue one tick and the events raised during it.
    pub fn record(&mut self, tick: &Tick, events: &[Event]) -> Result<(), LogError> {
        for e in events {
            self.push(Msg::Event(*e))?;
        }
        self.push(Msg::Tick(*tick))?;
        self.ticks += 1;
        Ok(())
    }

    fn push(&mut self, msg: Msg) -> Result<(), LogError> {
        let Some(queue) = self.queue.as_mut() else {
            return Err(LogError::Finished);
        };
        if queue.is_abandoned() {
            return Err(self.writer_error());
        }
        let mut msg = msg;
        let mut waited = false;
        loop {
            match queue.push(msg) {
                Ok(()) => return Ok(()),
                Err(rtrb::PushError::Full(back)) => {
                    msg = back;
                    if !waited {
                        waited = true;
                        self.waits += 1;
                    }
                    if queue.is_abandoned() {
                        return Err(self.writer_error());
                    }
                    std::thread::yield_now();
                }
            }
        }
    }

    /// The writer stopped early: its error.
    fn writer_error(&mut self) -> LogError {
        self.queue = None;
        match self.writer.take().map(JoinHandle::join) {
            Some(Ok(Err(e))) => e,
            Some(Ok(Ok(_))) => LogError::Writer {
                reason: "the writer stopped early".into(),
            },
            Some(Err(_)) => LogError::Writer {
                reason: "the writer thread panicked".into(),
            },
            None => LogError::Finished,
        }
    }

    /// Ticks queued so far.
    pub fn ticks(&self) -> u64 {
        self.ticks
    }

    /// Ticks the writer has written out by its last flush: a killed run's files hold at least
    /// these.
    pub fn flushed_ticks(&self) -> u64 {
        self.flushed.load(Ordering::Acquire)
    }

    /// Calls of [`record`](Self::record) that found the queue full and waited.
    pub fn waits(&self) -> u64 {
        self.waits
    }

    /// Let the writer write everything queued, finish the sink (flush, close) and hand it
    /// back.
    pub fn finish(mut self) -> Result<S, LogError> {
        self.queue = None;
        match self.writer.take().map(JoinHandle::join) {
            Some(Ok(r)) => r,
            Some(Err(_)) => Err(LogError::Writer {
                reason: "the writer thread panicked".into(),
            }),
            None => Err(LogError::Finished),
        }
    }
}

impl<S: RunSink + Send + 'static> Drop for BackgroundRecorder<S> {
    fn drop(&mut self) {
        self.queue = None;
        if let Some(w) = self.writer.take() {
            let _ = w.join();
        }
    }
}

fn write_loop<S: RunSink>(
    mut rec: Recorder<S>,
    mut rx: Consumer<Msg>,
    flushed: &AtomicU64,
) -> Result<S, LogError> {
    let mut events: Vec<Event> = Vec::with_capacity(16);
    loop {
        match rx.pop() {
            Ok(Msg::Event(e)) => events.push(e),
            Ok(Msg::Tick(t)) => {
                if rec.record(&t, &events)? {
                    flushed.store(rec.flushed_ticks(), Ordering::Release);
                }
                events.clear();
            }
            Err(_) => {
                if rx.is_abandoned() {
                    if rx.is_empty() {
                        break;
                    }
                    continue;
                }
                if rec.ticks() > rec.flushed_ticks() && rec.wall_flush_due() {
                    rec.flush()?;
                    flushed.store(rec.flushed_ticks(), Ordering::Release);
                }
                std::thread::sleep(IDLE_SLEEP);
            }
        }
    }
    let ticks = rec.ticks();
    let sink = rec.finish()?;
    flushed.store(ticks, Ordering::Release);
    Ok(sink)
}
