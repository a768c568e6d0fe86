// The C# example of the top-level README, verbatim below this comment: built
// with mcs against the Unity package's Deixis.cs and run under mono by capi_csharp_mono.
using System;
using Deixis;  // capi/unity/Runtime/Deixis.cs; libdeixis.so on the library path

static class Example
{
    static void Main()
    {
        Avatar avatar;
        using (Model model = Model.LoadDefault())  // or Model.LoadFile(path); throws DeixisException with the library's message
        {
            AvatarSettings settings = AvatarSettings.Default();  // model/Unity convention, 1.70 m
            settings.avatarRoot = new RootPlacement(2f, 1.6f, -1f, 90f);  // the avatar's eyes, facing +x
            avatar = new Avatar(model, settings);  // keeps the model alive
        }
        var head = new PoseData(new Vec3(0f, 1.6f, 0f), Quat.Identity);
        var wrist = new PoseData(new Vec3(0.22f, 1.3f, 0.35f), Quat.Identity);
        var fingertip = new Vec3(0.22f, 1.3f, 0.5f);
        var userTarget = new Vec3(0.5f, 1.2f, 3f);      // in the user's room
        var avatarTarget = new Vec3(-1f, 1f, 2.5f);     // the same object in the avatar's room
        var pose = new Effectors();
        for (int frame = 0; frame < 90; ++frame)        // any rate; here 90 Hz
        {
            double t = frame / 90.0;
            Status s = avatar.StepFrame(t, head, wrist, fingertip, userTarget, avatarTarget);
            if (s < Status.Ok) Console.Error.WriteLine("sample dropped: " + s);  // NaN, time going back, ...
            if (avatar.PoseAt(t, ref pose) && frame == 89)
                Console.WriteLine("avatar fingertip at " + pose.fingertipPosition.x + " " + pose.fingertipPosition.y + " " + pose.fingertipPosition.z);
        }
        avatar.Dispose();
    }
}
