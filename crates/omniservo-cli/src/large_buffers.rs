//! Image-sized buffers kept mapped, so that a DDS node gives back what a burst of large
//! images took (docs/results.md, "The node under load").
//!
//! glibc's malloc raises its mmap threshold to the size of every large block it frees, so
//! once a 3 MB image has come and gone, later ones are carved from the heap, which it returns
//! to the system only from its top: in the hour soak the node's resident memory rose from
//! 110 MB to 237 MB at one 2048×1536 burst (after 47 minutes) and stayed there. A fixed
//! threshold turns the adjustment off: every block of 1 MiB or more is mapped on its own and
//! unmapped when freed. Written by hand: one allocator parameter, no crate sets it.

/// Blocks at least this large (bytes) are mapped on their own: a 1024×768 mono image is
/// 768 KiB, 2048×1536 is 3 MiB.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
const MMAP_THRESHOLD: libc::c_int = 1 << 20;

/// Sets the threshold; before the node's DDS threads start.
pub fn keep_mapped() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: mallopt changes an allocator parameter and nothing else; glibc serializes it.
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, MMAP_THRESHOLD);
    }
}
