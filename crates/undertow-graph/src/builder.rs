//! Assembling a scene: unique names, ports, then a frozen [`Graph`].

use std::collections::HashMap;

use undertow_core::{Component, Env, PortId};

use crate::graph::Graph;

/// A scene that cannot be assembled.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum BuildError {
    /// A component name that cannot name output columns.
    #[error("component name `{0}`: expected a non-empty name without '.' or ','")]
    BadName(String),
    /// Two components with one name.
    #[error("two components are named `{0}`")]
    DuplicateName(String),
}

/// Collects components and ports; [`Builder::finish`] freezes the topology.
pub struct Builder {
    env: Env,
    components: Vec<Box<dyn Component>>,
    names: HashMap<String, usize>,
    ports: u32,
}

impl Builder {
    /// An empty scene in the environment `env`.
    pub fn new(env: Env) -> Self {
        Self {
            env,
            components: Vec::new(),
            names: HashMap::new(),
            ports: 0,
        }
    }

    /// The environment.
    pub fn env(&self) -> &Env {
        &self.env
    }

    /// A new port id (an attachment point a node will publish).
    pub fn new_port(&mut self) -> PortId {
        let id = PortId(self.ports);
        self.ports += 1;
        id
    }

    /// Adds a component; names must be unique and may not contain '.' (it separates the
    /// component from its column in outputs).
    pub fn add(&mut self, c: Box<dyn Component>) -> Result<usize, BuildError> {
        let name = c.name().to_string();
        if name.is_empty() || name.contains('.') || name.contains(',') {
            return Err(BuildError::BadName(name));
        }
        if self.names.contains_key(&name) {
            return Err(BuildError::DuplicateName(name));
        }
        self.names.insert(name, self.components.len());
        self.components.push(c);
        Ok(self.components.len() - 1)
    }

    /// Freezes the scene: lays out the state vector and allocates every buffer.
    pub fn finish(self) -> Graph {
        Graph::new(self.env, self.components, self.ports as usize)
    }
}
