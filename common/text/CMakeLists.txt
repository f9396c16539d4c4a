# Line and field text plumbing for every text reader: trajectory formats,
# device protocols, CSV sources. Allocation-free on the good path.
gtb_library(gtb_text SOURCES decimal_stamp.cc text_fields.cc DEPS gtb_base)
