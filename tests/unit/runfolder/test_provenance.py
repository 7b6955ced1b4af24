"""The processor named in ``provenance.cpu`` (harness.runfolder.provenance.cpu_description),
from /proc/cpuinfo texts of the kinds seen: x86 (``flags``), ARM (``Features``), neither."""

from __future__ import annotations

from harness.runfolder.provenance import CPU_FEATURES, cpu_description, provenance

X86 = """processor\t: 0
vendor_id\t: AuthenticAMD
cpu family\t: 25
model\t\t: 1
model name\t: AMD EPYC
stepping\t: 1
flags\t\t: fpu sse4_2 avx avx2 fma bmi2

processor\t: 1
vendor_id\t: OtherVendor
model name\t: Other
flags\t\t: fpu avx512f
"""
ARM = """processor\t: 0
BogoMIPS\t: 50.00
Features\t: fp asimd evtstrm aes sve
CPU implementer\t: 0x41
CPU architecture: 8
CPU variant\t: 0x1
CPU part\t: 0xd0c
"""


def test_x86_names_the_first_processor_and_its_kernel_features():
    assert cpu_description(X86) == ("AMD EPYC, vendor_id: AuthenticAMD, cpu family: 25, model: 1, "
                                    "stepping: 1 (sse4_2 avx avx2 fma)")


def test_arm_names_the_part_and_reads_features():
    assert cpu_description(ARM) == "CPU implementer: 0x41, CPU part: 0xd0c, CPU variant: 0x1 (asimd sve)"


def test_missing_or_partial_texts_say_what_is_unknown():
    assert cpu_description(None) == "unknown"
    assert cpu_description("") == "unknown"
    assert cpu_description("processor\t: 0\nBogoMIPS\t: 50\n") == "unknown"
    # a name without a feature line does not claim the features are absent
    assert cpu_description("model name\t: Foo\n") == "Foo (features unknown)"
    assert cpu_description("model name\t: Foo\nflags\t: fpu\n") == "Foo (none of " + " ".join(CPU_FEATURES) + ")"


def test_this_machines_provenance_names_a_processor():
    cpu = provenance()["cpu"]
    assert isinstance(cpu, str) and cpu
