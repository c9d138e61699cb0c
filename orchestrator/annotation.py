"""The model facts an encrypted FMU carries in its modelDescription.xml, under
VendorAnnotations/Tool[@name='EncDyn']/EncryptedOutputs (FMI 2.0) or
Annotations/Annotation[@type='EncDyn']/EncryptedOutputs (FMI 3.0) (written there from the model's
model.json by native_fmus/tools/gen_model.py): per encrypted output its degree, scale and number
of terms; the encrypted factors that eq. (1) bounds; the plaintext twin. Read with the standard
library's parser, within the limits of every model description (encdyn.modeldesc), so
`encdyn bound --fmu` stays light."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

from encdyn.errors import UserError

_PLACES = ("./VendorAnnotations/Tool[@name='EncDyn']/EncryptedOutputs",
           "./Annotations/Annotation[@type='EncDyn']/EncryptedOutputs")


@dataclass(frozen=True)
class Output:
    """One encrypted output as the FMU annotates it: decrypted at `scale`, a polynomial of
    `degree` with `terms` monomials."""

    name: str
    degree: int
    scale: int
    terms: int


@dataclass(frozen=True)
class Annotation:
    outputs: tuple[Output, ...]
    factors: tuple[str, ...]  # sums of products of the model's variables ("mm - mms")
    plain_twin: str | None

    def output(self, name: str, where: str) -> Output:
        for o in self.outputs:
            if o.name == name:
                return o
        raise UserError(f"{where}: '{name}' is not an encrypted output of this FMU (annotated: "
                        f"{', '.join(o.name for o in self.outputs) or 'none'})")


def read_annotation(fmu: Path) -> Annotation | None:
    """The EncDyn annotation of an FMU, None when it has none (a plaintext FMU)."""
    from encdyn.modeldesc import description_xml

    try:
        root = ET.fromstring(description_xml(fmu, str(fmu)))
    except ET.ParseError as exc:
        raise UserError(f"{fmu}: cannot read its modelDescription.xml ({exc})") from None
    place = next((p for p in map(root.find, _PLACES) if p is not None), None)
    if place is None:
        return None
    outputs = tuple(Output(o.get("name", ""), int(o.get("degree", "0")),
                           int(o.get("scale", o.get("degree", "0"))), int(o.get("terms", "0")))
                    for o in place.iterfind("Output"))
    factors = tuple(f.get("expression", "") for f in place.iterfind("Factor"))
    return Annotation(outputs, factors, place.get("plainTwin"))
