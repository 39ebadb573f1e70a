//! The FMI 3.0 logger: the categories of the 2.0 layer
//! ([`crate::fmi2::instance::LOG_CATEGORIES`]), each switched on or off by
//! fmi3SetDebugLogging, and a sink that is the importer's `logMessage` callback.

use super::ffi::Fmi3Status;
use crate::fmi2::instance::LOG_CATEGORIES;
use std::rc::Rc;

/// Receives `(status, category, message)`; the C layer forwards to the importer's callback.
pub type LogSink3 = Box<dyn Fn(Fmi3Status, &str, &str)>;

/// The log categories of the FMI 3.0 modelDescription.xml: `(name, description)`, the 2.0
/// layer's with the status names of FMI 3.0.
pub fn categories() -> Vec<(&'static str, String)> {
    LOG_CATEGORIES
        .iter()
        .map(|(name, description)| (*name, description.replace("fmi2", "fmi3")))
        .collect()
}

/// Message filter and sink; a clone shares the sink (the view of Intermediate Update Mode
/// logs through it while the instance is inside fmi3DoStep).
#[derive(Clone)]
pub struct Logger3 {
    sink: Option<Rc<LogSink3>>,
    enabled: Vec<bool>,
}

impl Logger3 {
    /// A logger with every category on (`logging_on`) or off.
    pub fn new(sink: Option<LogSink3>, logging_on: bool) -> Self {
        Logger3 {
            sink: sink.map(Rc::new),
            enabled: vec![logging_on; LOG_CATEGORIES.len()],
        }
    }

    fn index(category: &str) -> Option<usize> {
        LOG_CATEGORIES.iter().position(|(c, _)| *c == category)
    }

    /// Whether messages of `category` are delivered.
    pub fn is_enabled(&self, category: &str) -> bool {
        Self::index(category).is_some_and(|i| self.enabled[i])
    }

    /// Turns `categories` (all of them if empty or if it holds `logAll`) on or off; an
    /// unknown name is refused with the list of known ones and nothing changes.
    pub fn set(&mut self, on: bool, categories: &[&str]) -> Result<(), String> {
        if let Some(unknown) = categories.iter().find(|c| Self::index(c).is_none()) {
            let known: Vec<&str> = LOG_CATEGORIES.iter().map(|(n, _)| *n).collect();
            return Err(format!(
                "unknown log category `{unknown}`; known: {}",
                known.join(", ")
            ));
        }
        if categories.is_empty() || categories.contains(&"logAll") {
            self.enabled.iter_mut().for_each(|e| *e = on);
        } else {
            for i in categories.iter().filter_map(|c| Self::index(c)) {
                self.enabled[i] = on;
            }
        }
        Ok(())
    }

    /// Delivers the message if its category is on; discards, errors and fatal errors always
    /// (an importer with logging off still learns why a call failed).
    pub fn log(&self, status: Fmi3Status, category: &str, message: &str) {
        if status >= Fmi3Status::Discard || self.is_enabled(category) {
            if let Some(sink) = &self.sink {
                sink(status, category, message);
            }
        }
    }
}
