//! Wavemakers: a boundary mk driven as a piston or a flap to make a regular wave or an irregular
//! sea (`paddle`), with active absorption at the paddle (`awas`), or solitary waves (`solitary`). Their motion is carried out by
//! `motion` (the bodies' timelines); the wave theories they follow are in `waves`.

pub mod awas;
pub mod mlpiston;
pub mod paddle;
pub mod solitary;
pub mod stroke;
