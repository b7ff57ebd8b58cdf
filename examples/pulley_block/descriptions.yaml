# CAD-derived name (DLD) -> general language description (GLD), class and material.
Shaft-Support-Block-SSB-12-Cast-Aluminium:
  description: Block
  class: block
  material: cast aluminium
Drive-Shaft-12mm-Collared-M12-Threaded-End:
  description: Shaft
  class: shaft
  material: alloy steel
V-Belt-Pulley-60mm-Single-Groove-12mm-Bore:
  description: Pulley
  class: pulley
  material: aluminium
Flat-Washer-DIN125-M12-Zinc:
  description: Washer
  class: washer
  material: zinc-plated steel
Split-Lock-Washer-DIN127-M12:
  description: Lock washer
  class: washer
  material: steel
Hex-Nut-DIN934-M12-Class-8:
  description: Nut
  class: nut
  material: steel
