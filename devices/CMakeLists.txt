# devices/: HID drivers (see issue 5)
