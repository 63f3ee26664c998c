# Velodyne HDL-32E driver settings. Units: metres, degrees, seconds. Every key is optional
# (the value shown is the default); an unknown key is an error.
sensor:
  source: udp://192.168.1.201:2368  # the live source when none is given (factory address and port)
  receive_buffer_bytes: 8388608  # SO_RCVBUF of the live socket (~3.5 s of packets)
  silence_timeout_s: 0.2       # no packet for this long: the sensor is reported silent
calibration: hdl32e_calibration.yaml  # ros-drivers format; relative to this file; or a VeloView .xml
decoder:
  min_range: 0.4               # m; 0 keeps every non-zero return
  max_range: 130.0             # m
  return_mode: auto            # auto (trust the packet's byte) | strongest | last | dual
  firing_timing: sequential    # sequential (manual: 1.152 us x laser) | paired (ros-drivers, foxglove)
  packet_stamp: last_firing    # last_firing (manual: stamped at the end of the packet) | first_firing
  azimuth_interpolation: exact # exact | rounded (to 0.01 deg, as VeloView) | none (block azimuth)
assembler:
  cut_azimuth_deg: 0.0         # a scan starts at the first firing that passes this azimuth
  min_rpm: 300                 # the scan buffer holds one revolution at this speed
  max_returns: 2               # 2 sizes the buffer for dual-return mode
  max_gap_s: 0.1               # a longer silence ends the scan instead of joining across it
  point_clock: sensor          # sensor (its us stamps, put on the record clock) | record (each packet's record stamp)
