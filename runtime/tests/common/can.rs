//! A CAN frame of our own for the in-memory buses of the tests.

use embedded_can::{Id, StandardId};

#[derive(Clone, Debug, PartialEq)]
pub struct TestFrame {
    pub id: u16,
    pub data: Vec<u8>,
}

impl embedded_can::Frame for TestFrame {
    fn new(id: impl Into<Id>, data: &[u8]) -> Option<Self> {
        match id.into() {
            Id::Standard(s) if data.len() <= 8 => Some(TestFrame {
                id: s.as_raw(),
                data: data.to_vec(),
            }),
            _ => None,
        }
    }
    fn new_remote(_: impl Into<Id>, _: usize) -> Option<Self> {
        None
    }
    fn is_extended(&self) -> bool {
        false
    }
    fn is_remote_frame(&self) -> bool {
        false
    }
    fn id(&self) -> Id {
        Id::Standard(StandardId::new(self.id).unwrap())
    }
    fn dlc(&self) -> usize {
        self.data.len()
    }
    fn data(&self) -> &[u8] {
        &self.data
    }
}

#[derive(Debug)]
pub struct NoError;

impl embedded_can::Error for NoError {
    fn kind(&self) -> embedded_can::ErrorKind {
        embedded_can::ErrorKind::Other
    }
}
