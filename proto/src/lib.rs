//! The surfzone.v1 wire types: the coupling service (a wave model drives an SPH box's open
//! boundaries, window by window) and the jobs service. Generated from `proto/surfzone/v1`.

#[allow(clippy::all, missing_docs)]
pub mod v1 {
    tonic::include_proto!("surfzone.v1");

    /// The encoded file descriptor set, for gRPC reflection.
    pub const FILE_DESCRIPTOR_SET: &[u8] = tonic::include_file_descriptor_set!("surfzone_v1_descriptor");
}
