//! GPU time per pass from timestamp queries: two timestamps around each pass, read after the
//! frame's fence, masked to the queue's valid bits and scaled by `timestampPeriod`.

use ash::vk;

use crate::error::{Result, VkResultExt};
use crate::vk::device::Device;

/// One pass's GPU time; `gpu_ms` is None where the device has no timestamps.
#[derive(Clone, Debug, serde::Serialize)]
pub struct PassTime {
    pub name: String,
    pub gpu_ms: Option<f64>,
}

pub struct GpuTimer {
    pool: vk::QueryPool,
    capacity: u32,
    labels: Vec<String>,
    nanoseconds_per_tick: f64,
    valid_mask: u64,
}

/// A timing scope opened by [`GpuTimer::begin`].
#[must_use]
pub struct Scope(u32);

impl GpuTimer {
    /// `max_passes`: how many passes one frame can time (the frame's pass count).
    pub fn new(device: &Device, name: &str, max_passes: u32) -> Result<Option<GpuTimer>> {
        if !device.features.timestamps {
            return Ok(None);
        }
        let capacity = max_passes.max(1) * 2;
        let info = vk::QueryPoolCreateInfo::default()
            .query_type(vk::QueryType::TIMESTAMP)
            .query_count(capacity);
        // SAFETY: valid create info on a live device.
        let pool =
            unsafe { device.raw.create_query_pool(&info, None) }.call("vkCreateQueryPool")?;
        device.set_name(pool, name);
        let bits = device.timestamp_valid_bits;
        Ok(Some(GpuTimer {
            pool,
            capacity,
            labels: Vec::new(),
            nanoseconds_per_tick: f64::from(device.properties.limits.timestamp_period),
            valid_mask: if bits >= 64 {
                u64::MAX
            } else {
                (1u64 << bits) - 1
            },
        }))
    }

    /// Resets the queries at the start of a frame's command buffer.
    pub fn reset(&mut self, device: &Device, cmd: vk::CommandBuffer) {
        self.labels.clear();
        // SAFETY: `cmd` is recording; no query of this pool is in use by the GPU (fence waited).
        unsafe {
            device
                .raw
                .cmd_reset_query_pool(cmd, self.pool, 0, self.capacity)
        };
    }

    // Both timestamps wait for ALL_COMMANDS: the pass's time then starts when everything before it
    // has finished and ends when it has, so pass times add up to the frame and do not overlap.
    // A scope beyond the capacity is not timed (None) rather than a panic: the capacity is the
    // frame's pass count, so this only happens if a caller times more than it said it would.
    pub fn begin(&mut self, device: &Device, cmd: vk::CommandBuffer, label: &str) -> Option<Scope> {
        let index = self.labels.len() as u32 * 2;
        if index + 1 >= self.capacity {
            log::warn!("GpuTimer: no query left for {label}; it is not timed");
            return None;
        }
        self.labels.push(label.to_string());
        // SAFETY: the query was reset in `reset`.
        unsafe {
            device.raw.cmd_write_timestamp2(
                cmd,
                vk::PipelineStageFlags2::ALL_COMMANDS,
                self.pool,
                index,
            )
        };
        Some(Scope(index))
    }

    pub fn end(&self, device: &Device, cmd: vk::CommandBuffer, scope: Scope) {
        // SAFETY: as in `begin`.
        unsafe {
            device.raw.cmd_write_timestamp2(
                cmd,
                vk::PipelineStageFlags2::ALL_COMMANDS,
                self.pool,
                scope.0 + 1,
            )
        };
    }

    /// The times of the last frame, in recording order. Call after its fence has signalled.
    pub fn results(&self, device: &Device) -> Result<Vec<PassTime>> {
        let count = self.labels.len() * 2;
        if count == 0 {
            return Ok(Vec::new());
        }
        let mut ticks = vec![0u64; count];
        // SAFETY: the frame's fence signalled, so every written query is available.
        unsafe {
            device.raw.get_query_pool_results(
                self.pool,
                0,
                &mut ticks,
                vk::QueryResultFlags::TYPE_64 | vk::QueryResultFlags::WAIT,
            )
        }
        .call("vkGetQueryPoolResults")?;
        Ok(self
            .labels
            .iter()
            .enumerate()
            .map(|(i, label)| {
                let start = ticks[2 * i] & self.valid_mask;
                let end = ticks[2 * i + 1] & self.valid_mask;
                // Wrapping difference inside the valid bits: a counter wrap between the two reads.
                let elapsed = end.wrapping_sub(start) & self.valid_mask;
                PassTime {
                    name: label.to_string(),
                    gpu_ms: Some(elapsed as f64 * self.nanoseconds_per_tick * 1e-6),
                }
            })
            .collect())
    }

    /// The raw tick of the last timestamp written by the last frame (its end), masked to the
    /// valid bits. Call after the frame's fence has signalled.
    pub fn last_tick(&self, device: &Device) -> Result<Option<u64>> {
        let count = self.labels.len() as u32 * 2;
        if count == 0 {
            return Ok(None);
        }
        let mut tick = [0u64; 1];
        // SAFETY: the frame's fence signalled, so the query is available.
        unsafe {
            device.raw.get_query_pool_results(
                self.pool,
                count - 1,
                &mut tick,
                vk::QueryResultFlags::TYPE_64 | vk::QueryResultFlags::WAIT,
            )
        }
        .call("vkGetQueryPoolResults")?;
        Ok(Some(tick[0] & self.valid_mask))
    }

    pub fn destroy(self, device: &Device) {
        // SAFETY: the GPU finished with the pool (device idle).
        unsafe { device.raw.destroy_query_pool(self.pool, None) };
    }
}

/// CLOCK_MONOTONIC now, in nanoseconds: the time domain calibrated timestamps map GPU ticks to.
pub fn monotonic_ns() -> u64 {
    let mut now = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: a valid pointer to a timespec; CLOCK_MONOTONIC always exists on Linux.
    unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut now) };
    now.tv_sec as u64 * 1_000_000_000 + now.tv_nsec as u64
}

/// A GPU tick and the CLOCK_MONOTONIC time taken together (VK_EXT_calibrated_timestamps), to map
/// later ticks onto the CPU clock.
#[derive(Clone, Copy, Debug)]
pub struct Calibration {
    pub device_tick: u64,
    pub host_ns: u64,
    pub nanoseconds_per_tick: f64,
    /// The driver's bound on the two samples' distance, ns.
    pub max_deviation_ns: u64,
}

impl Calibration {
    /// None without the extension (or the CLOCK_MONOTONIC domain).
    pub fn take(device: &Device) -> Result<Option<Calibration>> {
        let Some(loader) = &device.calibrated else {
            return Ok(None);
        };
        let info = [
            vk::CalibratedTimestampInfoEXT::default().time_domain(vk::TimeDomainEXT::DEVICE),
            vk::CalibratedTimestampInfoEXT::default()
                .time_domain(vk::TimeDomainEXT::CLOCK_MONOTONIC),
        ];
        // SAFETY: both time domains were checked to be calibrateable when the device was made.
        let (values, deviation) = unsafe { loader.get_calibrated_timestamps(&info) }
            .call("vkGetCalibratedTimestampsEXT")?;
        let bits = device.timestamp_valid_bits;
        let mask = if bits >= 64 {
            u64::MAX
        } else {
            (1u64 << bits) - 1
        };
        Ok(Some(Calibration {
            device_tick: values[0] & mask,
            host_ns: values[1],
            nanoseconds_per_tick: f64::from(device.properties.limits.timestamp_period),
            max_deviation_ns: deviation,
        }))
    }

    /// A device tick as CLOCK_MONOTONIC nanoseconds.
    pub fn host_ns(&self, tick: u64) -> f64 {
        self.host_ns as f64 + (tick as f64 - self.device_tick as f64) * self.nanoseconds_per_tick
    }
}
