//! Shader modules from the SPIR-V that build.rs embeds, and a small SPIR-V reader that recovers
//! struct member offsets and binding numbers (so tests can hold the Rust twins to the GLSL).

use std::collections::HashMap;

use ash::vk;

use crate::error::{Error, Result, VkResultExt};
use crate::shaders::Spirv;
use crate::vk::device::Device;

pub fn words(spirv: &Spirv) -> Result<Vec<u32>> {
    ash::util::read_spv(&mut std::io::Cursor::new(spirv.bytes)).map_err(|e| Error::Shader {
        name: spirv.name,
        message: e.to_string(),
    })
}

pub fn module(device: &Device, spirv: &Spirv) -> Result<vk::ShaderModule> {
    let code = words(spirv)?;
    let info = vk::ShaderModuleCreateInfo::default().code(&code);
    // SAFETY: `code` is SPIR-V produced by glslang at build time.
    let module =
        unsafe { device.raw.create_shader_module(&info, None) }.call("vkCreateShaderModule")?;
    device.set_name(module, spirv.name);
    Ok(module)
}

/// What [`reflect`] reads from a module: names, member offsets, descriptor bindings.
#[derive(Default, Debug)]
pub struct Reflection {
    names: HashMap<u32, String>,
    member_names: HashMap<(u32, u32), String>,
    member_offsets: HashMap<(u32, u32), u32>,
    sets: HashMap<u32, u32>,
    bindings: HashMap<u32, u32>,
    /// specialization constant id → its `constant_id`
    spec_ids: HashMap<u32, u32>,
    /// pointer type id → pointee type id
    pointees: HashMap<u32, u32>,
    /// variable id → pointer type id
    variables: HashMap<u32, u32>,
}

// SPIR-V opcodes and decorations used here (SPIR-V spec §3.32 and §3.20).
const OP_NAME: u32 = 5;
const OP_MEMBER_NAME: u32 = 6;
const OP_TYPE_POINTER: u32 = 32;
const OP_VARIABLE: u32 = 59;
const OP_DECORATE: u32 = 71;
const OP_MEMBER_DECORATE: u32 = 72;
const DECORATION_SPEC_ID: u32 = 1;
const DECORATION_BINDING: u32 = 33;
const DECORATION_DESCRIPTOR_SET: u32 = 34;
const DECORATION_OFFSET: u32 = 35;
/// Words before the first instruction: magic, version, generator, bound, schema.
const HEADER_WORDS: usize = 5;

fn literal_string(words: &[u32]) -> String {
    let bytes: Vec<u8> = words
        .iter()
        .flat_map(|w| w.to_le_bytes())
        .take_while(|&b| b != 0)
        .collect();
    String::from_utf8_lossy(&bytes).into_owned()
}

pub fn reflect(words: &[u32]) -> Reflection {
    let mut r = Reflection::default();
    let mut at = HEADER_WORDS;
    while at < words.len() {
        let count = (words[at] >> 16) as usize;
        let opcode = words[at] & 0xffff;
        if count == 0 || at + count > words.len() {
            break;
        }
        let operands = &words[at + 1..at + count];
        match (opcode, operands) {
            (OP_NAME, [id, rest @ ..]) => {
                r.names.insert(*id, literal_string(rest));
            }
            (OP_MEMBER_NAME, [id, member, rest @ ..]) => {
                r.member_names.insert((*id, *member), literal_string(rest));
            }
            (OP_TYPE_POINTER, [id, _class, pointee]) => {
                r.pointees.insert(*id, *pointee);
            }
            (OP_VARIABLE, [pointer, id, ..]) => {
                r.variables.insert(*id, *pointer);
            }
            (OP_DECORATE, [id, DECORATION_SPEC_ID, value]) => {
                r.spec_ids.insert(*id, *value);
            }
            (OP_DECORATE, [id, DECORATION_BINDING, value]) => {
                r.bindings.insert(*id, *value);
            }
            (OP_DECORATE, [id, DECORATION_DESCRIPTOR_SET, value]) => {
                r.sets.insert(*id, *value);
            }
            (OP_MEMBER_DECORATE, [id, member, DECORATION_OFFSET, value]) => {
                r.member_offsets.insert((*id, *member), *value);
            }
            _ => {}
        }
        at += count;
    }
    r
}

impl Reflection {
    /// `(member name, byte offset)` of every member of the struct type named `name`, in order;
    /// None when no struct of that name carries offsets (it is not used in a block).
    pub fn struct_offsets(&self, name: &str) -> Option<Vec<(String, u32)>> {
        let ids = self
            .names
            .iter()
            .filter(|(_, n)| *n == name)
            .map(|(id, _)| *id);
        for id in ids {
            let mut members = Vec::new();
            while let Some(offset) = self.member_offsets.get(&(id, members.len() as u32)) {
                let member_name = self
                    .member_names
                    .get(&(id, members.len() as u32))
                    .cloned()
                    .unwrap_or_default();
                members.push((member_name, *offset));
            }
            if !members.is_empty() {
                return Some(members);
            }
        }
        None
    }

    /// The `constant_id` of the specialization constant named `name`.
    pub fn spec_id(&self, name: &str) -> Option<u32> {
        self.spec_ids
            .iter()
            .find(|(id, _)| self.names.get(id).is_some_and(|n| n == name))
            .map(|(_, &constant_id)| constant_id)
    }

    /// `(set, binding)` of the resource whose variable, or whose block type, is named `name`.
    pub fn binding(&self, name: &str) -> Option<(u32, u32)> {
        self.variables.iter().find_map(|(&variable, pointer)| {
            let block = self.pointees.get(pointer).and_then(|t| self.names.get(t));
            let named = self.names.get(&variable).is_some_and(|n| n == name)
                || block.is_some_and(|n| n == name);
            let binding = self.bindings.get(&variable)?;
            named.then(|| (self.sets.get(&variable).copied().unwrap_or(0), *binding))
        })
    }
}
