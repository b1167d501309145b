# systemd/: the mocapd unit and the default config (issue 4). The unit's paths follow the meson
# prefix; it installs into systemd's system unit dir (from pkg-config, re-rooted at our prefix),
# or prefix/lib/systemd/system without systemd.pc. The config goes to sysconfdir/mocapd.
prefix = get_option('prefix')
unit_conf = configuration_data()
unit_conf.set('SBINDIR', prefix / get_option('sbindir'))
unit_conf.set('SYSCONFDIR', prefix / get_option('sysconfdir'))
mocapd_unit = configure_file(input : 'mocapd.service.in', output : 'mocapd.service',
  configuration : unit_conf)
systemd_pc = dependency('systemd', required : false)
unit_dir = prefix / 'lib' / 'systemd' / 'system'
if systemd_pc.found()
  unit_dir = systemd_pc.get_variable(pkgconfig : 'systemdsystemunitdir',
    pkgconfig_define : ['root_prefix', prefix],
    default_value : unit_dir)
endif
install_data(mocapd_unit, install_dir : unit_dir)
install_data('mocapd.json', install_dir : get_option('sysconfdir') / 'mocapd')
# mocap-hub (issue 19): its unit, hardened as mocapd's, and an example config fronting the local
# mocapd on its default endpoints.
mocap_hub_unit = configure_file(input : 'mocap-hub.service.in', output : 'mocap-hub.service',
  configuration : unit_conf)
install_data(mocap_hub_unit, install_dir : unit_dir)
install_data('mocap-hub.json', install_dir : get_option('sysconfdir') / 'mocapd')
# The unit's LoadCredential= directory for CURVE keys (empty: no security until keys are put in).
install_emptydir(get_option('sysconfdir') / 'mocapd' / 'keys', install_mode : 'rwx------')
# mocap-hub's (its own key pair, its clients, the daemons' public keys).
install_emptydir(get_option('sysconfdir') / 'mocapd' / 'hub-keys', install_mode : 'rwx------')
